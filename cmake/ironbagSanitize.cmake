# Sanitizer and fuzzing builds (docs/reliability.md). Both apply to every target of this build
# (the library, its tests and programs), so they are meant for a build folder of their own:
#   IRONBAG_SANITIZE=address,undefined   AddressSanitizer + UndefinedBehaviorSanitizer (GCC or Clang)
#   IRONBAG_SANITIZE=thread              ThreadSanitizer
#   IRONBAG_BUILD_FUZZ=ON                libFuzzer targets tests/fuzz/fuzz_<parser> (Clang only):
#                                        everything is built with -fsanitize=fuzzer-no-link,address,undefined
# Any undefined behaviour stops the program (-fno-sanitize-recover), so a test cannot pass over it.
set(IRONBAG_SANITIZE "" CACHE STRING "Build everything with these sanitizers: address,undefined | thread | empty")
option(IRONBAG_BUILD_FUZZ "Build the libFuzzer targets tests/fuzz/fuzz_<parser> (needs CC=clang CXX=clang++)" OFF)

if(IRONBAG_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "IRONBAG_BUILD_FUZZ needs Clang (libFuzzer): configure with CC=clang CXX=clang++ "
                        "(Debian: clang libclang-rt-14-dev, installed by scripts/setup.sh)")
  endif()
  if(IRONBAG_SANITIZE)
    message(FATAL_ERROR "IRONBAG_BUILD_FUZZ brings its own sanitizers (address,undefined): leave IRONBAG_SANITIZE empty")
  endif()
  # Coverage instrumentation and the sanitizers for every object; the fuzz targets alone link
  # libFuzzer's main (-fsanitize=fuzzer, tests/fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  # The conventional macro of fuzzing builds, for the one source that uses it: the depth PNG
  # reader then skips chunk CRCs.
  set_source_files_properties(${PROJECT_SOURCE_DIR}/ironbag/io/depth_png.cpp PROPERTIES
                              COMPILE_DEFINITIONS FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION)
  add_link_options(-fsanitize=address,undefined)
elseif(IRONBAG_SANITIZE)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    message(FATAL_ERROR "IRONBAG_SANITIZE needs GCC or Clang")
  endif()
  if(NOT IRONBAG_SANITIZE MATCHES "^(address,undefined|undefined,address|address|undefined|thread)$")
    message(FATAL_ERROR "IRONBAG_SANITIZE must be address,undefined, address, undefined or thread (got ${IRONBAG_SANITIZE})")
  endif()
  add_compile_options(-fsanitize=${IRONBAG_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${IRONBAG_SANITIZE})
  # GCC's manual (Instrumentation Options): sanitizers raise the rate of false -Wmaybe-uninitialized
  # warnings. GCC 12 gives them inside libstdc++'s std::regex and std::optional<Eigen::Vector3d>
  # copies here; the normal build keeps the warning, where it is reliable.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
  if(IRONBAG_SANITIZE STREQUAL "thread")
    # The ifunc resolvers of IRONBAG_HOT_LOOP's target_clones run while the dynamic loader
    # relocates the program, before ThreadSanitizer's runtime is set up, and crash in its
    # instrumentation: the TSan build runs the baseline loops (core/simd.hpp), which the other
    # builds check give the same results.
    add_compile_definitions(IRONBAG_NO_DISPATCH)
  endif()
endif()
