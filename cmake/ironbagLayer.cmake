# ironbag_layer(NAME FOLDERS dir... PUBLIC dep... PRIVATE dep...)
# One library per layer: target ironbag_NAME, alias and export name ironbag::NAME, built from every
# .cpp under ironbag/<dir>/ of its folders. The headers under those folders are installed, except
# those in a detail/ folder, which are private to the library. Appends the target to
# IRONBAG_INSTALL_TARGETS in the caller's scope.
function(ironbag_layer name)
  cmake_parse_arguments(PARSE_ARGV 1 LAYER "" "" "FOLDERS;PUBLIC;PRIVATE")
  set(sources)
  set(headers)
  foreach(folder IN LISTS LAYER_FOLDERS)
    file(GLOB_RECURSE folder_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/ironbag/${folder}/*.cpp)
    file(GLOB_RECURSE folder_headers CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/ironbag/${folder}/*.hpp)
    list(FILTER folder_headers EXCLUDE REGEX "/detail/")
    list(APPEND sources ${folder_sources})
    list(APPEND headers ${folder_headers})
  endforeach()
  set(target ironbag_${name})
  add_library(${target} ${sources})
  add_library(ironbag::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON
                                             VERSION ${PROJECT_VERSION})
  target_sources(${target} PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES ${headers})
  # Private headers (detail/) are found from the source tree while building, never installed.
  target_include_directories(${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_features(${target} PUBLIC cxx_std_20)
  target_link_libraries(${target} PUBLIC ${LAYER_PUBLIC} PRIVATE ${LAYER_PRIVATE})
  ironbag_warnings(${target})
  ironbag_optimise(${target})
  set(IRONBAG_INSTALL_TARGETS ${IRONBAG_INSTALL_TARGETS} ${target} PARENT_SCOPE)
endfunction()
