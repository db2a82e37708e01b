cmake_minimum_required(VERSION 3.24)
project(ironbag VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "IRON-BAG: classify humans and objects in depth data (NDT maps + bag of IRON words)")

option(IRONBAG_BUILD_SIM "Build the virtual depth sensor (Embree, assimp, libzip)" ON)
option(IRONBAG_BUILD_CLI "Build the ironbag command" ON)
option(IRONBAG_BUILD_TESTS "Build the tests" ${PROJECT_IS_TOP_LEVEL})
option(IRONBAG_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})

if(PROJECT_IS_TOP_LEVEL AND NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # A default for direct `cmake -B build` use; a parent project's choice is never overridden.
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(cmake/ironbagWarnings.cmake)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nanoflann 1.4 REQUIRED)
find_package(TBB 2021 REQUIRED)
find_package(Boost 1.74 REQUIRED)            # header-only parts: Math (chi-squared), CRC
find_package(nlohmann_json 3.10 REQUIRED)
find_package(PNG REQUIRED)
find_package(liblzf 3.6 REQUIRED)          # PCD binary_compressed

# ---- the core library: one folder per module ------------------------------------------------
file(GLOB IRONBAG_CORE_SOURCES CONFIGURE_DEPENDS
     ironbag/core/*.cpp ironbag/ndt/*.cpp ironbag/iron/*.cpp ironbag/bag/*.cpp
     ironbag/classify/*.cpp ironbag/segment/*.cpp ironbag/io/*.cpp ironbag/eval/*.cpp
     ironbag/sim/shapes.cpp)
file(GLOB_RECURSE IRONBAG_CORE_HEADERS CONFIGURE_DEPENDS ironbag/*.hpp)
list(FILTER IRONBAG_CORE_HEADERS EXCLUDE REGEX "/sim/")
list(FILTER IRONBAG_CORE_HEADERS EXCLUDE REGEX "/ironbag/[^/]+/detail/[^/]+$")  # private headers: never installed
list(APPEND IRONBAG_CORE_HEADERS ${CMAKE_CURRENT_SOURCE_DIR}/ironbag/sim/shapes.hpp)

add_library(ironbag ${IRONBAG_CORE_SOURCES})
add_library(ironbag::ironbag ALIAS ironbag)
target_sources(ironbag PUBLIC FILE_SET HEADERS BASE_DIRS ${CMAKE_CURRENT_SOURCE_DIR} FILES ${IRONBAG_CORE_HEADERS})
target_compile_features(ironbag PUBLIC cxx_std_20)
set_target_properties(ironbag PROPERTIES POSITION_INDEPENDENT_CODE ON VERSION ${PROJECT_VERSION})
target_link_libraries(ironbag
  PUBLIC Eigen3::Eigen TBB::tbb
  PRIVATE nanoflann::nanoflann Boost::headers nlohmann_json::nlohmann_json PNG::PNG liblzf::liblzf)
target_compile_definitions(ironbag PRIVATE IRONBAG_VERSION="${PROJECT_VERSION}")
ironbag_warnings(ironbag)
ironbag_optimise(ironbag)

# ---- the virtual sensor: heavy dependencies stay outside the core ----------------------------
if(IRONBAG_BUILD_SIM)
  find_package(embree 3 REQUIRED)
  find_package(assimp REQUIRED)
  # Debian's libzip CMake config also demands the zipcmp/zipmerge/ziptool programs; pkg-config
  # finds the library alone.
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(LIBZIP REQUIRED IMPORTED_TARGET libzip)
  file(GLOB IRONBAG_SIM_SOURCES CONFIGURE_DEPENDS ironbag/sim/*.cpp)
  list(FILTER IRONBAG_SIM_SOURCES EXCLUDE REGEX "/sim/shapes.cpp$")
  file(GLOB IRONBAG_SIM_HEADERS CONFIGURE_DEPENDS ironbag/sim/*.hpp)
  list(FILTER IRONBAG_SIM_HEADERS EXCLUDE REGEX "/sim/shapes.hpp$")
  add_library(ironbag_sim ${IRONBAG_SIM_SOURCES})
  add_library(ironbag::sim ALIAS ironbag_sim)
  set_target_properties(ironbag_sim PROPERTIES EXPORT_NAME sim POSITION_INDEPENDENT_CODE ON)
  target_sources(ironbag_sim PUBLIC FILE_SET HEADERS BASE_DIRS ${CMAKE_CURRENT_SOURCE_DIR} FILES ${IRONBAG_SIM_HEADERS})
  target_link_libraries(ironbag_sim PUBLIC ironbag PRIVATE embree assimp::assimp PkgConfig::LIBZIP
                        nlohmann_json::nlohmann_json TBB::tbb)
  ironbag_warnings(ironbag_sim)
  ironbag_optimise(ironbag_sim)
endif()

if(IRONBAG_BUILD_CLI)
  add_subdirectory(apps/cli)
endif()
if(IRONBAG_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(IRONBAG_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# ---- install: headers, libraries, command, CMake package -------------------------------------
include(CMakePackageConfigHelpers)
set(IRONBAG_INSTALL_TARGETS ironbag)
if(TARGET ironbag_sim)
  list(APPEND IRONBAG_INSTALL_TARGETS ironbag_sim)
endif()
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
