cmake_minimum_required(VERSION 3.21)
project(ilp VERSION 0.1.0 DESCRIPTION "Inverse lighting design by coverage optimisation"
        LANGUAGES C CXX)

option(ILP_WERROR "Treat warnings as errors" OFF)
option(ILP_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(ILP_BUILD_BENCH "Build the benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(ILP_BUILD_OPENCL "Build the OpenCL estimator plugin" ON)
option(ILP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
# ILP_BUILD_PYTHON (the `ilp` Python module, python/): on when Python 3 and pybind11 are found.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
# Plugins live in a folder beside libilp, in the build tree exactly as after installation, so
# that the loader's default search ("beside the loaded libilp") works in both.
set(ILP_PLUGIN_SUBDIR "ilp/plugins")
set(ILP_INSTALL_PLUGINDIR "${CMAKE_INSTALL_LIBDIR}/${ILP_PLUGIN_SUBDIR}")
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/bin")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/lib")
set(ILP_PLUGIN_OUTPUT_DIRECTORY "${PROJECT_BINARY_DIR}/lib/${ILP_PLUGIN_SUBDIR}")

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(IlpWarnings)
include(IlpSanitizers)
include(IlpUnity)

# Every dependency comes from Debian 12 packages (scripts/install-deps.sh).
find_package(Threads REQUIRED)
find_package(embree 3 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
# Eigen takes glibc's malloc as 16-byte aligned except under AddressSanitizer, where it aligns by
# hand (a pointer offset from malloc's): code compiled both ways would then free another's
# allocations wrongly. scripts/sanitize.sh links the tests' uninstrumented objects with the
# instrumented library objects (tests/CMakeLists.txt, ILP_TESTS_INTERNAL_OBJECTS_FROM), so every
# build uses the hand alignment: one more allocation word per Eigen vector, nothing else.
add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=0)
find_package(OpenMesh REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(nlohmann_json 3 REQUIRED)
find_package(PNG REQUIRED)
# COIN-OR CLP (coinor-libclp-dev): the linear programs of requirements goals.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CLP REQUIRED IMPORTED_TARGET clp)

add_subdirectory(libilp)
include(IlpPlugin)
add_subdirectory(plugins/common)
add_subdirectory(plugins/estimator_direct)
add_subdirectory(plugins/estimator_pathtrace)
if(ILP_BUILD_OPENCL)
  add_subdirectory(plugins/estimator_opencl)
endif()
add_subdirectory(cli)

# The Python module. Debian's pybind11, numpy and Blender belong to the system interpreter, so
# that one is preferred over whatever `python3` comes first on PATH (pyenv, a venv).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python interpreter the ilp module is built for")
endif()
find_package(Python3 3.8 QUIET COMPONENTS Interpreter Development.Module)
if(Python3_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(ILP_SANITIZE)
  # An ASan-instrumented extension cannot load into the uninstrumented interpreter (nor Blender).
  option(ILP_BUILD_PYTHON "Build the ilp Python module (pybind11)" OFF)
  message(STATUS "ilp Python module: off under ILP_SANITIZE (the interpreter is not instrumented)")
elseif(Python3_FOUND AND pybind11_FOUND)
  option(ILP_BUILD_PYTHON "Build the ilp Python module (pybind11)" ON)
else()
  option(ILP_BUILD_PYTHON "Build the ilp Python module (pybind11)" OFF)
  if(NOT pybind11_FOUND)
    set(pybind11_FOUND FALSE)
  endif()
  message(STATUS "ilp Python module: off (Python 3 found: ${Python3_FOUND}; pybind11 found: ${pybind11_FOUND};"
                 " Debian: apt-get install python3-dev pybind11-dev python3-pybind11)")
endif()
if(ILP_BUILD_PYTHON)
  add_subdirectory(python)
endif()

# The CMake package and pkg-config file (see examples/ for consumers of both). Paths inside are
# relative to the install prefix, so an installation can be moved or unpacked anywhere.
include(CMakePackageConfigHelpers)
set(ILP_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/ilp")
install(EXPORT ilpTargets NAMESPACE ilp:: DESTINATION "${ILP_INSTALL_CMAKEDIR}")
configure_package_config_file(cmake/ilpConfig.cmake.in "${PROJECT_BINARY_DIR}/ilpConfig.cmake"
  INSTALL_DESTINATION "${ILP_INSTALL_CMAKEDIR}" PATH_VARS ILP_INSTALL_PLUGINDIR)
# Before 1.0 a minor release may break the C++ API (the soname says the same, libilp.so.0.1).
if(PROJECT_VERSION_MAJOR EQUAL 0)
  set(ILP_PACKAGE_COMPATIBILITY SameMinorVersion)
else()
  set(ILP_PACKAGE_COMPATIBILITY SameMajorVersion)
endif()
write_basic_package_version_file("${PROJECT_BINARY_DIR}/ilpConfigVersion.cmake"
  COMPATIBILITY ${ILP_PACKAGE_COMPATIBILITY})
install(FILES "${PROJECT_BINARY_DIR}/ilpConfig.cmake" "${PROJECT_BINARY_DIR}/ilpConfigVersion.cmake"
  cmake/IlpPlugin.cmake DESTINATION "${ILP_INSTALL_CMAKEDIR}")
# pkg-config paths follow ${pcfiledir} (relocatable) unless the layout uses absolute dirs.
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  set(ILP_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
  set(ILP_PC_LIBDIR "${CMAKE_INSTALL_FULL_LIBDIR}")
  set(ILP_PC_INCLUDEDIR "${CMAKE_INSTALL_FULL_INCLUDEDIR}")
  set(ILP_PC_PLUGINDIR "${CMAKE_INSTALL_FULL_LIBDIR}/${ILP_PLUGIN_SUBDIR}")
else()
  file(RELATIVE_PATH ILP_PC_UP "/ilp-root/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/ilp-root")
  string(REGEX REPLACE "/$" "" ILP_PC_UP "${ILP_PC_UP}")
  set(ILP_PC_PREFIX "\${pcfiledir}/${ILP_PC_UP}")
  set(ILP_PC_LIBDIR "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
  set(ILP_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
  set(ILP_PC_PLUGINDIR "\${prefix}/${ILP_INSTALL_PLUGINDIR}")
endif()
configure_file(cmake/ilp.pc.in "${PROJECT_BINARY_DIR}/ilp.pc" @ONLY)
install(FILES "${PROJECT_BINARY_DIR}/ilp.pc" DESTINATION "${CMAKE_INSTALL_LIBDIR}/pkgconfig")

# API reference: `cmake --build <dir> --target docs` (not part of ALL) -> <dir>/docs/html.
find_package(Doxygen QUIET)
if(DOXYGEN_FOUND)
  file(WRITE "${PROJECT_BINARY_DIR}/Doxyfile.build"
    "@INCLUDE = ${PROJECT_SOURCE_DIR}/docs/Doxyfile\n"
    "OUTPUT_DIRECTORY = ${PROJECT_BINARY_DIR}/docs\n"
    "WARN_LOGFILE = ${PROJECT_BINARY_DIR}/docs/doxygen-warnings.log\n")
  add_custom_target(docs
    COMMAND ${CMAKE_COMMAND} -E make_directory "${PROJECT_BINARY_DIR}/docs"
    COMMAND Doxygen::doxygen "${PROJECT_BINARY_DIR}/Doxyfile.build"
    WORKING_DIRECTORY "${PROJECT_SOURCE_DIR}/docs"
    COMMENT "API reference -> ${PROJECT_BINARY_DIR}/docs/html/index.html"
    VERBATIM)
endif()

if(ILP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ILP_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# Unity builds (ILP_UNITY_BUILD, cmake/IlpUnity.cmake) for the targets with many sources; each
# bench program and test-fixture plugin is a single file already.
# Folders that share a unit (ilp_unity_unit): most of a unit's compile time is instantiating and
# optimising the templates its files share (nlohmann/json, Eigen, doctest, the standard library),
# once per unit, so few large units cost less CPU than many small ones (measured in
# cmake/IlpUnity.cmake). The library's three: its readers and writers of files (JSON, OBJ,
# glTF), the solver with the requirements' LP route, and the rest (candidates, estimators,
# luminaires, geometry, render). A helper in an anonymous namespace needs a name unique within
# its unit.
ilp_unity_unit(io libilp/src/exporters libilp/src/goal libilp/src/report libilp/src/scene libilp/src/session)
ilp_unity_unit(solver libilp/src/requirements libilp/src/solver libilp/src/solver/baselines)
ilp_unity_unit(core libilp/src/candidates libilp/src/contribution libilp/src/core libilp/src/estimator
  libilp/src/geometry libilp/src/luminaire libilp/src/parallel libilp/src/render)
ilp_unity_unit(tests tests/cli tests/conformance tests/hostile tests/package tests/plugin tests/unit)
ilp_unity_by_folder(ilp_objects ilp_cli ilp_tests ilp_tests_internal estimator_pathtrace estimator_opencl)
# The Python module: seven binding files that each parse pybind11's headers (12 s CPU apiece).
if(TARGET ilp_python)
  ilp_unity_by_folder(ilp_python)
endif()
