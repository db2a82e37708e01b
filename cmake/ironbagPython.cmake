# What the Python module (python/) needs: a Python interpreter with its headers, and pybind11
# (Debian: python3-dev, pybind11-dev; numpy is needed at run time only). Sets
# IRONBAG_PYTHON_FOUND. The interpreter defaults to the system's /usr/bin/python3 (Debian's, which
# imports python3-numpy) rather than the first python3 on PATH (a pyenv or conda one, say);
# -DPython_EXECUTABLE=/path/to/python3 builds for another.
set(IRONBAG_PYTHON_FOUND FALSE)
if(NOT DEFINED IRONBAG_BUILD_PYTHON OR IRONBAG_BUILD_PYTHON)
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python interpreter the ironbag module is built for")
  endif()
  find_package(Python 3.8 COMPONENTS Interpreter Development.Module QUIET)
  if(Python_FOUND)
    find_package(pybind11 2.6 CONFIG QUIET)
    if(pybind11_FOUND)
      set(IRONBAG_PYTHON_FOUND TRUE)
    endif()
  endif()
endif()
