# ilp_add_estimator_plugin(<target> SOURCES <files...> [LIBRARIES <libs...>]
#                          [OUTPUT_DIRECTORY <dir>] [INSTALL_DESTINATION <dir>] [NO_INSTALL])
#
# Builds an estimator plugin as a loadable module that sees only the plugin SDK (plugin_abi.h,
# plugin.hpp: headers, nothing to link) and exports only ilp_plugin_entry: hidden visibility,
# plus (on ELF) a linker version script, since template instantiations from the standard
# library and symbols of static libraries escape -fvisibility=hidden; two plugins bundling
# different copies of a library then cannot interpose on each other or on the host.
#
# This one file serves two callers:
#  - the libilp source tree: the module goes to ILP_PLUGIN_OUTPUT_DIRECTORY (the folder beside
#    the built libilp, where the loader looks by default) and is installed into
#    ILP_INSTALL_PLUGINDIR; with OUTPUT_DIRECTORY (test fixtures) it is built there and not
#    installed. The project's warning set applies.
#  - a third-party project after find_package(ilp CONFIG): the module goes to
#    <build>/plugins (or OUTPUT_DIRECTORY), so `ILP_PLUGIN_PATH=<build>/plugins ilp estimators`
#    finds it straight away, and is installed into INSTALL_DESTINATION, by default
#    ${CMAKE_INSTALL_LIBDIR}/ilp/plugins under the project's own install prefix: the folder
#    an installed libilp searches when both share a prefix. NO_INSTALL skips installation.
#    Nothing of libilp's own build (warning flags, options) leaks into the plugin.
include_guard(GLOBAL)
include(GNUInstallDirs)

# Decided once, when this file is included: in the source tree the SDK is a real target named
# ilp_plugin_sdk; from an installed package it is the imported ilp::plugin_sdk alone. The tree's
# folders are captured too, so that a superproject that adds libilp with add_subdirectory()
# can call the function from its own directories, where libilp's variables are not visible.
if(TARGET ilp_plugin_sdk)
  set_property(GLOBAL PROPERTY ILP_PLUGIN_HELPER_IN_TREE TRUE)
  set_property(GLOBAL PROPERTY ILP_PLUGIN_HELPER_OUTPUT_DIRECTORY "${ILP_PLUGIN_OUTPUT_DIRECTORY}")
  set_property(GLOBAL PROPERTY ILP_PLUGIN_HELPER_INSTALL_DIRECTORY "${ILP_INSTALL_PLUGINDIR}")
else()
  set_property(GLOBAL PROPERTY ILP_PLUGIN_HELPER_IN_TREE FALSE)
endif()

function(ilp_add_estimator_plugin target)
  cmake_parse_arguments(ARG "NO_INSTALL" "OUTPUT_DIRECTORY;INSTALL_DESTINATION" "SOURCES;LIBRARIES"
                        ${ARGN})
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "ilp_add_estimator_plugin(${target}): unexpected arguments: ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  if(NOT ARG_SOURCES)
    message(FATAL_ERROR "ilp_add_estimator_plugin(${target}): SOURCES is required")
  endif()
  if(NOT TARGET ilp::plugin_sdk)
    message(FATAL_ERROR "ilp_add_estimator_plugin(${target}): ilp::plugin_sdk is not defined; "
                        "call find_package(ilp CONFIG REQUIRED) first")
  endif()
  get_property(in_tree GLOBAL PROPERTY ILP_PLUGIN_HELPER_IN_TREE)

  add_library(${target} MODULE ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE ilp::plugin_sdk ${ARG_LIBRARIES})
  set_target_properties(${target} PROPERTIES
    PREFIX "" CXX_VISIBILITY_PRESET hidden C_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
  if(CMAKE_SYSTEM_NAME MATCHES "Linux|BSD")
    set(map "${CMAKE_BINARY_DIR}/ilp_plugin_exports.map")
    if(NOT EXISTS "${map}")
      file(WRITE "${map}" "{\n  global: ilp_plugin_entry;\n  local: *;\n};\n")
    endif()
    target_link_options(${target} PRIVATE "LINKER:--exclude-libs,ALL" "LINKER:--version-script=${map}")
    set_property(TARGET ${target} APPEND PROPERTY LINK_DEPENDS "${map}")
  endif()

  if(in_tree)
    if(ARG_OUTPUT_DIRECTORY)
      set(out_dir "${ARG_OUTPUT_DIRECTORY}")
    else()
      get_property(out_dir GLOBAL PROPERTY ILP_PLUGIN_HELPER_OUTPUT_DIRECTORY)
      if(NOT ARG_NO_INSTALL)
        if(ARG_INSTALL_DESTINATION)
          set(dest "${ARG_INSTALL_DESTINATION}")
        else()
          get_property(dest GLOBAL PROPERTY ILP_PLUGIN_HELPER_INSTALL_DIRECTORY)
        endif()
        install(TARGETS ${target} LIBRARY DESTINATION "${dest}")
      endif()
    endif()
    if(COMMAND ilp_set_warnings)
      ilp_set_warnings(${target})
    endif()
  else()
    if(ARG_OUTPUT_DIRECTORY)
      set(out_dir "${ARG_OUTPUT_DIRECTORY}")
    else()
      set(out_dir "${PROJECT_BINARY_DIR}/plugins")
    endif()
    if(NOT ARG_NO_INSTALL)
      if(ARG_INSTALL_DESTINATION)
        set(dest "${ARG_INSTALL_DESTINATION}")
      else()
        set(dest "${CMAKE_INSTALL_LIBDIR}/ilp/plugins")
      endif()
      install(TARGETS ${target} LIBRARY DESTINATION "${dest}")
    endif()
  endif()
  set_target_properties(${target} PROPERTIES LIBRARY_OUTPUT_DIRECTORY "${out_dir}")
endfunction()
