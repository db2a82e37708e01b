find_package(CLI11 REQUIRED)
file(GLOB IRONBAG_CLI_SOURCES CONFIGURE_DEPENDS *.cpp)
add_executable(ironbag_cli ${IRONBAG_CLI_SOURCES})
set_target_properties(ironbag_cli PROPERTIES OUTPUT_NAME ironbag)
target_link_libraries(ironbag_cli PRIVATE ironbag::core ironbag::io ironbag::eval ironbag::sim CLI11::CLI11
                      nlohmann_json::nlohmann_json TBB::tbb)
target_compile_definitions(ironbag_cli PRIVATE IRONBAG_CLI_VERSION="${PROJECT_VERSION}")
ironbag_warnings(ironbag_cli)
install(TARGETS ironbag_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
