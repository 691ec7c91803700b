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
  PRIVATE embree Eigen3::Eigen OpenMeshCore nlohmann_json::nlohmann_json PNG::PNG PkgConfig::CLP ${CMAKE_DL_LIBS})
target_compile_definitions(ilp PRIVATE ILP_PLUGIN_SUBDIR="${ILP_PLUGIN_SUBDIR}")
# Before 1.0 every minor release may change the C++ ABI, so the soname carries major.minor
# (libilp.so.0.1); from 1.0 on it is the major version alone. ilpConfigVersion.cmake agrees.
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(ILP_SOVERSION "${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}")
else()
  set(ILP_SOVERSION "${PROJECT_VERSION_MAJOR}")
endif()
set_target_properties(ilp PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${ILP_SOVERSION}
  CXX_VISIBILITY_PRESET default EXPORT_NAME ilp)
# Calls inside libilp bind to libilp's own functions (-Bsymbolic-functions), never to a copy of
# the same inline or template function that the host program happens to export: a host built at
# -O0 (a debug build, or the test driver) would otherwise run its unoptimised copies of Eigen's
# product kernels and of ilp/math.hpp's operators inside the solver (ELF interposition; measured
# as a sixth of a sanitizer test's profile before this flag).
target_link_options(ilp PRIVATE -Wl,-Bsymbolic-functions)
# The public headers use C++17 (std::optional, if constexpr), so consumers are told so.
target_compile_features(ilp PUBLIC cxx_std_17)
ilp_set_warnings(ilp)

# The plugin SDK: headers only, so third-party plugins link nothing of ours.
add_library(ilp_plugin_sdk INTERFACE)
add_library(ilp::plugin_sdk ALIAS ilp_plugin_sdk)
target_include_directories(ilp_plugin_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(ilp_plugin_sdk INTERFACE cxx_std_17)
set_target_properties(ilp_plugin_sdk PROPERTIES EXPORT_NAME plugin_sdk)

# Installation: the shared library (runtime + namelink for developers), the public headers, and
# both targets in one export set so find_package(ilp) recreates ilp::ilp and ilp::plugin_sdk.
# Embree, OpenMesh, Eigen, PNG and nlohmann are PRIVATE to a shared library, so they stay out of
# the exported interface: a consumer needs only Threads.
install(TARGETS ilp ilp_plugin_sdk EXPORT ilpTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/ilp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}
  FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp")
