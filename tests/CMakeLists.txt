find_package(GTest REQUIRED)
include(GoogleTest)

# Shared helpers for tests (synthetic data, brute-force references).
file(GLOB IRONBAG_TEST_SUPPORT CONFIGURE_DEPENDS support/*.cpp)
add_library(ironbag_test_support STATIC ${IRONBAG_TEST_SUPPORT})
target_include_directories(ironbag_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(ironbag_test_support PUBLIC ironbag GTest::gtest)
target_compile_definitions(ironbag_test_support PUBLIC
  IRONBAG_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  IRONBAG_CLI="$<TARGET_FILE:ironbag_cli>"
  IRONBAG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# One test program per tests/test_<name>.cpp; tests/sim/test_*.cpp need the simulator.
file(GLOB IRONBAG_TESTS CONFIGURE_DEPENDS test_*.cpp)
foreach(src IN LISTS IRONBAG_TESTS)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ironbag_test_support GTest::gtest_main nlohmann_json::nlohmann_json)
  ironbag_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

if(TARGET ironbag_sim)
  file(GLOB IRONBAG_SIM_TESTS CONFIGURE_DEPENDS sim/test_*.cpp)
  foreach(src IN LISTS IRONBAG_SIM_TESTS)
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE ironbag_test_support ironbag_sim GTest::gtest_main nlohmann_json::nlohmann_json)
    ironbag_warnings(${name})
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)
  endforeach()
endif()

# Results must not depend on the instruction set the hot loops run on (ironbag/core/simd.hpp):
# the stages' sources are built a second time with runtime dispatch off, and one program prints
# every hot-loop result with each build (tests/isa).
file(GLOB IRONBAG_STAGE_SOURCES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/ironbag/core/*.cpp ${PROJECT_SOURCE_DIR}/ironbag/ndt/*.cpp
     ${PROJECT_SOURCE_DIR}/ironbag/iron/*.cpp ${PROJECT_SOURCE_DIR}/ironbag/bag/*.cpp)
# A third build leaves out the AVX-512 versions (IRONBAG_NO_AVX512), so that the AVX2 ones are
# checked on CPUs that have AVX-512 too.
foreach(variant IN ITEMS baseline avx2)
  add_library(ironbag_${variant} STATIC ${IRONBAG_STAGE_SOURCES}
              ${PROJECT_SOURCE_DIR}/ironbag/classify/neighbour_index.cpp ${PROJECT_SOURCE_DIR}/ironbag/sim/shapes.cpp)
  target_include_directories(ironbag_${variant} PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_features(ironbag_${variant} PUBLIC cxx_std_20)
  target_compile_definitions(ironbag_${variant} PRIVATE IRONBAG_VERSION="${PROJECT_VERSION}")
  target_link_libraries(ironbag_${variant} PUBLIC Eigen3::Eigen TBB::tbb
                        PRIVATE nanoflann::nanoflann Boost::headers nlohmann_json::nlohmann_json)
  ironbag_optimise(ironbag_${variant})
endforeach()
target_compile_definitions(ironbag_baseline PUBLIC IRONBAG_NO_DISPATCH)
target_compile_definitions(ironbag_avx2 PUBLIC IRONBAG_NO_AVX512)
# Test `name`: tests/isa/<dump>.cpp built against the `dispatched` library and its `baseline`
# and `avx2` builds must print the same (tests/isa/compare.cmake).
function(ironbag_isa_test name dump dispatched baseline avx2)
  foreach(variant IN ITEMS dispatched baseline avx2)
    add_executable(${dump}_${variant} isa/${dump}.cpp)
    ironbag_warnings(${dump}_${variant})
    target_link_libraries(${dump}_${variant} PRIVATE ${${variant}})
  endforeach()
  add_test(NAME ${name}
           COMMAND ${CMAKE_COMMAND} -DDISPATCHED=$<TARGET_FILE:${dump}_dispatched>
                   -DBASELINE=$<TARGET_FILE:${dump}_baseline> -DAVX2=$<TARGET_FILE:${dump}_avx2>
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/${dump} -P ${CMAKE_CURRENT_SOURCE_DIR}/isa/compare.cmake)
endfunction()
ironbag_isa_test(results_do_not_depend_on_the_instruction_set isa_dump ironbag ironbag_baseline ironbag_avx2)

# The same for the simulator's dispatched loops (render, floor removal): its sources that those
# need, built again against each variant of the stages.
if(TARGET ironbag_sim)
  set(IRONBAG_SIM_ISA_SOURCES scene.cpp floor.cpp depth_sensor.cpp depth_sensor_rng.cpp raycaster.cpp mesh.cpp)
  list(TRANSFORM IRONBAG_SIM_ISA_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/ironbag/sim/)
  foreach(variant IN ITEMS baseline avx2)
    add_library(ironbag_sim_${variant} STATIC ${IRONBAG_SIM_ISA_SOURCES})
    target_link_libraries(ironbag_sim_${variant} PUBLIC ironbag_${variant} PRIVATE embree assimp::assimp)
    ironbag_optimise(ironbag_sim_${variant})
  endforeach()
  ironbag_isa_test(sim_results_do_not_depend_on_the_instruction_set isa_dump_sim ironbag_sim ironbag_sim_baseline
                   ironbag_sim_avx2)
endif()

# The library installs and a find_package consumer builds against it (style habit 8).
add_test(NAME install_and_consume
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(install_and_consume PROPERTIES TIMEOUT 600)
