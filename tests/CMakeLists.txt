find_package(GTest REQUIRED)

# Shared helpers for tests (synthetic data, brute-force references, paths, temp folders).
file(GLOB IRONBAG_TEST_SUPPORT CONFIGURE_DEPENDS support/*.cpp)
add_library(ironbag_test_support STATIC ${IRONBAG_TEST_SUPPORT})
target_include_directories(ironbag_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR})
target_link_libraries(ironbag_test_support PUBLIC ironbag::core ironbag::io ironbag::sim GTest::gtest)
target_compile_definitions(ironbag_test_support PUBLIC
  IRONBAG_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared"
  IRONBAG_CLI="$<TARGET_FILE:ironbag_cli>"
  IRONBAG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# One test program per tests/test_<name>.cpp and tests/sim/test_<name>.cpp, each one ctest test:
# a program's expensive fixtures (trained models, rendered data) are built once for all its
# cases (SetUpTestSuite), not once per case as a ctest process per case would.
file(GLOB IRONBAG_TESTS CONFIGURE_DEPENDS test_*.cpp sim/test_*.cpp)
foreach(src IN LISTS IRONBAG_TESTS)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE ironbag_test_support ironbag::eval GTest::gtest_main
                        nlohmann_json::nlohmann_json)
  ironbag_warnings(${name})
  add_test(NAME ${name} COMMAND ${name} --gtest_brief=1)
  set_tests_properties(${name} PROPERTIES TIMEOUT 900)
endforeach()
# The programs that run the command (test::cli_path) need it built, also when only they are
# built (make test-tsan builds its test programs only).
foreach(name IN ITEMS test_cli test_eval test_model_faults test_paper_preset test_sim_dataset
                      test_sim_end_to_end test_sim_scene_dataset test_sim_walk)
  add_dependencies(${name} ironbag_cli)
endforeach()

# The sanitizer builds (IRONBAG_SANITIZE, docs/reliability.md) leave out the instruction-set
# variant libraries and the install test: they check results and packaging, not memory or
# threads, and would double the sanitizer build's time (the dispatched hot loops run in every
# test above). A consumer of a sanitized install would have to be built with the sanitizer too.
if(IRONBAG_SANITIZE)
  return()
endif()

# Results must not depend on the instruction set the hot loops run on (ironbag/core/simd.hpp):
# the stages' sources are built a second time with runtime dispatch off, and a third time
# without the AVX-512 versions (IRONBAG_NO_AVX512), so that the AVX2 ones are checked on CPUs
# that have AVX-512 too; one program prints every hot-loop result with each build (tests/isa).
file(GLOB_RECURSE IRONBAG_STAGE_SOURCES CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/ironbag/core/*.cpp ${PROJECT_SOURCE_DIR}/ironbag/ndt/*.cpp
     ${PROJECT_SOURCE_DIR}/ironbag/iron/*.cpp ${PROJECT_SOURCE_DIR}/ironbag/bag/*.cpp)
foreach(variant IN ITEMS baseline avx2)
  add_library(ironbag_${variant} STATIC ${IRONBAG_STAGE_SOURCES}
              ${PROJECT_SOURCE_DIR}/ironbag/classify/neighbour_index.cpp ${PROJECT_SOURCE_DIR}/ironbag/segment/floor.cpp
              ${PROJECT_SOURCE_DIR}/ironbag/sim/shapes.cpp)
  target_include_directories(ironbag_${variant} PUBLIC ${PROJECT_SOURCE_DIR})
  target_compile_features(ironbag_${variant} PUBLIC cxx_std_20)
  target_compile_definitions(ironbag_${variant} PRIVATE IRONBAG_VERSION="${PROJECT_VERSION}")
  target_link_libraries(ironbag_${variant} PUBLIC Eigen3::Eigen TBB::tbb
                        PRIVATE nanoflann::nanoflann Boost::headers nlohmann_json::nlohmann_json)
  ironbag_optimise(ironbag_${variant})
endforeach()
target_compile_definitions(ironbag_baseline PUBLIC IRONBAG_NO_DISPATCH)
target_compile_definitions(ironbag_avx2 PUBLIC IRONBAG_NO_AVX512)
# Test `name`: tests/isa/<dump>.cpp built against the libraries `dispatched`, `baseline` and
# `avx2` must print the same (tests/isa/compare.cmake).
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
ironbag_isa_test(results_do_not_depend_on_the_instruction_set isa_dump "ironbag::core;ironbag::sim"
                 ironbag_baseline ironbag_avx2)

# The same for the simulator's dispatched loops (render) and the floor removal on its frames: the
# simulator's sources that those need, built again against each variant of the stages.
set(IRONBAG_SIM_ISA_SOURCES scene.cpp multi_scene.cpp detail/render_core.cpp depth_sensor.cpp depth_sensor_rng.cpp raycaster.cpp
                            mesh.cpp)
list(TRANSFORM IRONBAG_SIM_ISA_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/ironbag/sim/)
foreach(variant IN ITEMS baseline avx2)
  add_library(ironbag_sim_${variant} STATIC ${IRONBAG_SIM_ISA_SOURCES})
  target_link_libraries(ironbag_sim_${variant} PUBLIC ironbag_${variant} PRIVATE embree assimp::assimp)
  ironbag_optimise(ironbag_sim_${variant})
endforeach()
ironbag_isa_test(sim_results_do_not_depend_on_the_instruction_set isa_dump_sim ironbag::sim ironbag_sim_baseline
                 ironbag_sim_avx2)

# The library installs, and find_package consumers build against it (examples/consumer links
# ironbag::core alone, examples/consumer_sim ironbag::sim).
add_test(NAME install_and_consume
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run.cmake)
set_tests_properties(install_and_consume PROPERTIES TIMEOUT 600)
