# The `ilp` program: one file per subcommand, wired together by command.hpp's registry.
file(GLOB ILP_CLI_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_executable(ilp_cli ${ILP_CLI_SOURCES})
set_target_properties(ilp_cli PROPERTIES OUTPUT_NAME ilp
  INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
target_link_libraries(ilp_cli PRIVATE ilp::ilp Boost::program_options nlohmann_json::nlohmann_json)
ilp_set_warnings(ilp_cli)
install(TARGETS ilp_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
