# libilp: the estimator-independent core. One folder per stage of the data flow.
file(GLOB_RECURSE ILP_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
add_library(ilp SHARED ${ILP_SOURCES})
add_library(ilp::ilp ALIAS ilp)
target_include_directories(ilp PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(ilp
  PUBLIC Threads::Threads
  PRIVATE embree Eigen3::Eigen OpenMeshCore nlohmann_json::nlohmann_json PNG::PNG ${CMAKE_DL_LIBS})
target_compile_definitions(ilp PRIVATE ILP_PLUGIN_SUBDIR="${ILP_PLUGIN_SUBDIR}")
set_target_properties(ilp PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  CXX_VISIBILITY_PRESET default EXPORT_NAME ilp)
ilp_set_warnings(ilp)

# The plugin SDK: headers only, so third-party plugins link nothing of ours.
add_library(ilp_plugin_sdk INTERFACE)
add_library(ilp::plugin_sdk ALIAS ilp_plugin_sdk)
target_include_directories(ilp_plugin_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(ilp_plugin_sdk PROPERTIES EXPORT_NAME plugin_sdk)
