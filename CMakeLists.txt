cmake_minimum_required(VERSION 3.24)
project(ironbag VERSION 0.2.0 LANGUAGES CXX
        DESCRIPTION "IRON-BAG: classify humans and objects in depth data (NDT maps + bag of IRON words)")

option(IRONBAG_BUILD_SIM "Build the virtual depth sensor, ironbag::sim (Embree, assimp, libzip)" ON)
option(IRONBAG_BUILD_CLI "Build the ironbag command (needs IRONBAG_BUILD_SIM)" ON)
option(IRONBAG_BUILD_TESTS "Build the tests (need IRONBAG_BUILD_SIM and IRONBAG_BUILD_CLI)" ${PROJECT_IS_TOP_LEVEL})
option(IRONBAG_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})

if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # A default for direct `cmake -B build` use; a parent project's choice is never overridden.
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
foreach(needs_sim IN ITEMS IRONBAG_BUILD_CLI IRONBAG_BUILD_TESTS IRONBAG_BUILD_BENCH)
  if(${needs_sim} AND NOT IRONBAG_BUILD_SIM)
    message(FATAL_ERROR "${needs_sim} needs IRONBAG_BUILD_SIM=ON (the command, the tests and the benchmarks render their data)")
  endif()
endforeach()

include(GNUInstallDirs)
include(cmake/ironbagWarnings.cmake)
include(cmake/ironbagLayer.cmake)
include(cmake/ironbagSanitize.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nanoflann 1.4 REQUIRED)
find_package(TBB 2021 REQUIRED)
find_package(Boost 1.74 REQUIRED)            # header-only parts: Math (chi-squared), CRC
find_package(nlohmann_json 3.10 REQUIRED)

# ---- the layers: core <- io <- eval, core <- io <- sim (cmake/ironbagLayer.cmake) ------------
# core: the method itself (ndt, iron, bag, classify with the model file, segment).
ironbag_layer(core FOLDERS core ndt iron bag classify segment
              PUBLIC Eigen3::Eigen TBB::tbb
              PRIVATE nanoflann::nanoflann Boost::headers nlohmann_json::nlohmann_json)
target_compile_definitions(ironbag_core PRIVATE IRONBAG_VERSION="${PROJECT_VERSION}")

# io: point-cloud and depth-image files, data-set folders.
find_package(PNG REQUIRED)
find_package(liblzf 3.6 REQUIRED)          # PCD binary_compressed
ironbag_layer(io FOLDERS io PUBLIC ironbag::core PRIVATE nlohmann_json::nlohmann_json PNG::PNG liblzf::liblzf)

# eval: the paper's evaluation protocols, JSON results and the HTML report.
ironbag_layer(eval FOLDERS eval PUBLIC ironbag::core ironbag::io PRIVATE nlohmann_json::nlohmann_json)

# sim: the virtual PrimeSense sensor over 3D models, and analytic demo shapes.
if(IRONBAG_BUILD_SIM)
  find_package(embree 3 REQUIRED)
  find_package(assimp REQUIRED)
  # Debian's libzip CMake config also demands the zipcmp/zipmerge/ziptool programs; pkg-config
  # finds the library alone.
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
  ironbag_layer(sim FOLDERS sim PUBLIC ironbag::core ironbag::io
                PRIVATE embree assimp::assimp PkgConfig::LIBZIP nlohmann_json::nlohmann_json)
endif()

# What most users link: the method and the file readers (ironbag/ironbag.hpp).
add_library(ironbag INTERFACE)
add_library(ironbag::ironbag ALIAS ironbag)
target_link_libraries(ironbag INTERFACE ironbag::core ironbag::io)
set_target_properties(ironbag PROPERTIES EXPORT_NAME ironbag)
target_sources(ironbag INTERFACE FILE_SET HEADERS BASE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
               FILES ${CMAKE_CURRENT_SOURCE_DIR}/ironbag/ironbag.hpp)
list(APPEND IRONBAG_INSTALL_TARGETS ironbag)

if(IRONBAG_BUILD_CLI)
  add_subdirectory(apps/cli)
endif()
if(IRONBAG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(IRONBAG_BUILD_TESTS OR IRONBAG_BUILD_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(IRONBAG_BUILD_BENCH)
  add_subdirectory(bench)
endif()
# The Python module `ironbag` (python/): ON by default when pybind11 and the Python headers are found.
include(cmake/ironbagPython.cmake)
option(IRONBAG_BUILD_PYTHON "Build the Python module (pybind11)" ${IRONBAG_PYTHON_FOUND})
if(IRONBAG_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# ---- install: headers, libraries, command, CMake package -------------------------------------
include(CMakePackageConfigHelpers)
install(TARGETS ${IRONBAG_INSTALL_TARGETS} EXPORT ironbagTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
        FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT ironbagTargets NAMESPACE ironbag:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ironbag)
configure_package_config_file(cmake/ironbagConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/ironbagConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ironbag)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/ironbagConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/ironbagConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/ironbagConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ironbag)
