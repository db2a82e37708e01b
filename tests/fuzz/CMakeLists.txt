# Fuzz targets, one per parser (docs/reliability.md). tests/fuzz/fuzz_<name>.cpp defines
# LLVMFuzzerTestOneInput; it is built twice:
#  - IRONBAG_BUILD_FUZZ=ON (Clang): the libFuzzer program fuzz_<name>, run by scripts/fuzz.sh;
#  - IRONBAG_BUILD_TESTS=ON (any compiler): fuzz_regress_<name>, the same entry point under
#    regress_main.cpp, and the ctest test fuzz_regressions_<name>, which feeds it the committed
#    seeds (seeds/<name>/) and every input that once found a defect (regressions/<name>/).
set(IRONBAG_FUZZ_TARGETS pcd ply xyz depth_png intrinsics model config catalog)
set(IRONBAG_FUZZ_LIBS_catalog ironbag::sim)

foreach(name IN LISTS IRONBAG_FUZZ_TARGETS)
  set(libs ironbag::core ironbag::io Boost::headers ${IRONBAG_FUZZ_LIBS_${name}})
  if(IRONBAG_BUILD_FUZZ)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_link_libraries(fuzz_${name} PRIVATE ${libs})
    target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    ironbag_warnings(fuzz_${name})
  endif()
  if(IRONBAG_BUILD_TESTS)
    add_executable(fuzz_regress_${name} fuzz_${name}.cpp regress_main.cpp)
    target_link_libraries(fuzz_regress_${name} PRIVATE ${libs})
    target_include_directories(fuzz_regress_${name} PRIVATE ${PROJECT_SOURCE_DIR})
    ironbag_warnings(fuzz_regress_${name})
    set(inputs)
    foreach(folder IN ITEMS seeds regressions)
      if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/${name})
        list(APPEND inputs ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/${name})
      endif()
    endforeach()
    add_test(NAME fuzz_regressions_${name} COMMAND fuzz_regress_${name} ${inputs})
  endif()
endforeach()

# The generated seeds (binary encodings, PNG, models): scripts/fuzz.sh writes them with this.
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE ironbag::core ironbag::io ironbag::sim)
ironbag_warnings(fuzz_make_seeds)
