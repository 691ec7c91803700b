# libilp: the estimator-independent core. One folder per stage of the data flow.
#
# The sources compile once, into the object library ilp_objects; the shared library libilp is
# linked from those objects, and so are the test driver of the internals (tests/) and the
# benchmarks that time internal stages (bench/), which need symbols libilp does not export.
# Everything compiles with hidden visibility: only what the public headers mark ILP_API
# (ilp/export.hpp, generated below) is exported from libilp.so, and the test
# export.libilp_symbols says so of every exported symbol.
file(GLOB_RECURSE ILP_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
set(ILP_GENERATED_INCLUDE_DIR "${CMAKE_CURRENT_BINARY_DIR}/include")
add_library(ilp_objects OBJECT ${ILP_SOURCES})
target_include_directories(ilp_objects
  PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include ${ILP_GENERATED_INCLUDE_DIR}
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
# PUBLIC: a program that links the objects themselves links their dependencies too.
target_link_libraries(ilp_objects
  PUBLIC Threads::Threads embree Eigen3::Eigen OpenMeshCore nlohmann_json::nlohmann_json PNG::PNG
         PkgConfig::CLP ${CMAKE_DL_LIBS})
# ILP_BUILDING_LIBRARY: ILP_API means "export" (it means "import" elsewhere; the same on ELF).
# ILP_PLUGIN_DIR_FROM_PROGRAM: where a program that links these objects itself (bin/) finds the
# build tree's plugins (PluginRegistry::default_plugin_folder).
file(RELATIVE_PATH ILP_PLUGIN_DIR_FROM_PROGRAM "${CMAKE_RUNTIME_OUTPUT_DIRECTORY}" "${ILP_PLUGIN_OUTPUT_DIRECTORY}")
target_compile_definitions(ilp_objects PRIVATE ILP_PLUGIN_SUBDIR="${ILP_PLUGIN_SUBDIR}"
  ILP_PLUGIN_DIR_FROM_PROGRAM="${ILP_PLUGIN_DIR_FROM_PROGRAM}" ILP_BUILDING_LIBRARY)
target_compile_features(ilp_objects PUBLIC cxx_std_17)
set_target_properties(ilp_objects PROPERTIES
  CXX_VISIBILITY_PRESET hidden C_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON
  DEFINE_SYMBOL ILP_BUILDING_LIBRARY)
ilp_set_warnings(ilp_objects)

# ilp/export.hpp (ILP_API, ILP_NO_EXPORT, ILP_DEPRECATED) and ilp/version.hpp (from
# project(VERSION)), generated into the build tree and installed with the other headers.
include(GenerateExportHeader)
generate_export_header(ilp_objects BASE_NAME ILP EXPORT_MACRO_NAME ILP_API
  EXPORT_FILE_NAME "${ILP_GENERATED_INCLUDE_DIR}/ilp/export.hpp")
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/include/ilp/version.hpp.in
  "${ILP_GENERATED_INCLUDE_DIR}/ilp/version.hpp" @ONLY)

add_library(ilp SHARED $<TARGET_OBJECTS:ilp_objects>)
add_library(ilp::ilp ALIAS ilp)
target_include_directories(ilp PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${ILP_GENERATED_INCLUDE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(ilp
  PUBLIC Threads::Threads
  PRIVATE embree OpenMeshCore PNG::PNG PkgConfig::CLP ${CMAKE_DL_LIBS})
# Before 1.0 every minor release may change the C++ ABI, so the soname carries major.minor
# (libilp.so.0.1); from 1.0 on it is the major version alone. ilpConfigVersion.cmake agrees.
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(ILP_SOVERSION "${PROJECT_VERSION_MAJOR}.${PROJECT_VERSION_MINOR}")
else()
  set(ILP_SOVERSION "${PROJECT_VERSION_MAJOR}")
endif()
set_target_properties(ilp PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${ILP_SOVERSION} EXPORT_NAME ilp)
# Calls inside libilp bind to libilp's own functions (-Bsymbolic-functions), never to a copy of
# the same inline or template function that the host program happens to export: a host built at
# -O0 (a debug build, or the test driver) would otherwise run its unoptimised copies of Eigen's
# product kernels and of ilp/math.hpp's operators inside the solver (ELF interposition; measured
# as a sixth of a sanitizer test's profile before this flag).
target_link_options(ilp PRIVATE -Wl,-Bsymbolic-functions)
# Hidden visibility leaves two kinds of symbol exported that are no API: template instantiations
# from the standard library (its namespace is declared visibility("default")), and symbols of
# static libraries linked in. The version script keeps the ilp:: names and the C ABI's ilp_*
# only, as IlpPlugin.cmake does for plugins; it can only narrow what visibility exported.
if(CMAKE_SYSTEM_NAME MATCHES "Linux|BSD")
  set(ILP_EXPORT_MAP "${CMAKE_CURRENT_SOURCE_DIR}/libilp.map")
  target_link_options(ilp PRIVATE "LINKER:--exclude-libs,ALL" "LINKER:--version-script=${ILP_EXPORT_MAP}")
  set_property(TARGET ilp APPEND PROPERTY LINK_DEPENDS "${ILP_EXPORT_MAP}")
endif()
# The public headers use C++17 (std::optional, if constexpr), so consumers are told so.
target_compile_features(ilp PUBLIC cxx_std_17)

# The plugin SDK: headers only, so third-party plugins link nothing of ours.
add_library(ilp_plugin_sdk INTERFACE)
add_library(ilp::plugin_sdk ALIAS ilp_plugin_sdk)
target_include_directories(ilp_plugin_sdk INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<BUILD_INTERFACE:${ILP_GENERATED_INCLUDE_DIR}>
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
install(FILES "${ILP_GENERATED_INCLUDE_DIR}/ilp/export.hpp" "${ILP_GENERATED_INCLUDE_DIR}/ilp/version.hpp"
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ilp)
