# The Python module `ironbag`: the package's Python files (ironbag/) over the extension _ironbag
# (src/, one binding file per layer). The build tree holds an importable copy
# (PYTHONPATH=<build>/python); `cmake --install` puts it where the interpreter imports packages
# from under the prefix (IRONBAG_PYTHON_INSTALL_DIR).
if(NOT IRONBAG_PYTHON_FOUND)
  message(FATAL_ERROR "IRONBAG_BUILD_PYTHON needs pybind11 and the Python headers "
                      "(Debian: pybind11-dev python3-dev; scripts/setup.sh installs them)")
endif()

set(IRONBAG_PYTHON_SOURCES
    src/module.cpp src/errors.cpp src/config.cpp src/arrays.cpp
    src/io.cpp src/ndt.cpp src/iron.cpp src/bag.cpp src/classify.cpp src/train.cpp src/segment.cpp)
# NO_EXTRAS: no link-time optimisation (the hot code is in the library, built without it).
pybind11_add_module(_ironbag MODULE NO_EXTRAS ${IRONBAG_PYTHON_SOURCES})
target_link_libraries(_ironbag PRIVATE ironbag::ironbag)
ironbag_warnings(_ironbag)
# $<1:...>: the same folder for every configuration, beside the Python files.
set_target_properties(_ironbag PROPERTIES LIBRARY_OUTPUT_DIRECTORY $<1:${CMAKE_CURRENT_BINARY_DIR}/ironbag>)
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  # The library's symbols (linked in statically today) stay inside the module.
  target_link_options(_ironbag PRIVATE -Wl,--exclude-libs,ALL)
endif()

set(IRONBAG_PYTHON_FILES __init__.py __init__.pyi py.typed)
foreach(file IN LISTS IRONBAG_PYTHON_FILES)
  configure_file(ironbag/${file} ${CMAKE_CURRENT_BINARY_DIR}/ironbag/${file} COPYONLY)
endforeach()

# ---- install: the interpreter's platlib relative to its prefix (Debian: lib/python3.11/dist-packages,
# which /usr/bin/python3 imports from under /usr/local and /usr) ---------------------------------
if(NOT DEFINED IRONBAG_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python_EXECUTABLE} -c
            "import os, sysconfig as s; print(os.path.relpath(s.get_path('platlib'), s.get_path('data')))"
    OUTPUT_VARIABLE platlib OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE rc)
  file(TO_CMAKE_PATH "${platlib}" platlib)
  if(NOT rc EQUAL 0 OR platlib MATCHES "^\\.\\." OR IS_ABSOLUTE "${platlib}")
    set(platlib lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages)
  endif()
  set(IRONBAG_PYTHON_INSTALL_DIR ${platlib} CACHE STRING
      "Where the Python package ironbag installs, relative to the install prefix")
endif()
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  # Should the library become shared, the installed module finds it in the prefix's lib folder.
  file(RELATIVE_PATH to_libdir /prefix/${IRONBAG_PYTHON_INSTALL_DIR}/ironbag /prefix/${CMAKE_INSTALL_LIBDIR})
  set_target_properties(_ironbag PROPERTIES INSTALL_RPATH "$ORIGIN/${to_libdir}")
endif()
install(TARGETS _ironbag LIBRARY DESTINATION ${IRONBAG_PYTHON_INSTALL_DIR}/ironbag COMPONENT python)
list(TRANSFORM IRONBAG_PYTHON_FILES PREPEND ironbag/ OUTPUT_VARIABLE installed_files)
install(FILES ${installed_files} DESTINATION ${IRONBAG_PYTHON_INSTALL_DIR}/ironbag COMPONENT python)

# ---- tests: pytest, one ctest entry per tests/test_*.py, on data the ironbag command renders -------
if(IRONBAG_BUILD_TESTS AND TARGET ironbag_cli)
  file(GLOB IRONBAG_PYTHON_TESTS CONFIGURE_DEPENDS tests/test_*.py)
  foreach(test IN LISTS IRONBAG_PYTHON_TESTS)
    get_filename_component(name ${test} NAME_WE)
    add_test(NAME python_${name}
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test})
    set_tests_properties(python_${name} PROPERTIES TIMEOUT 300 ENVIRONMENT
      "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR};PYTHONDONTWRITEBYTECODE=1;IRONBAG_CLI=$<TARGET_FILE:ironbag_cli>;IRONBAG_SOURCE_DIR=${PROJECT_SOURCE_DIR};IRONBAG_BUILD_DIR=${PROJECT_BINARY_DIR};IRONBAG_PYTHON_INSTALL_DIR=${IRONBAG_PYTHON_INSTALL_DIR};IRONBAG_CMAKE=${CMAKE_COMMAND}")
  endforeach()
endif()
