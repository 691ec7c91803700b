cmake_minimum_required(VERSION 3.21)
project(ilp VERSION 0.1.0 DESCRIPTION "Inverse lighting design by coverage optimisation"
        LANGUAGES C CXX)

option(ILP_WERROR "Treat warnings as errors" OFF)
option(ILP_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(ILP_BUILD_BENCH "Build the benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(ILP_BUILD_OPENCL "Build the OpenCL estimator plugin" ON)
option(ILP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)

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

# Every dependency comes from Debian 12 packages (scripts/install-deps.sh).
find_package(Threads REQUIRED)
find_package(embree 3 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS program_options)
find_package(nlohmann_json 3 REQUIRED)
find_package(PNG REQUIRED)

add_subdirectory(libilp)
include(IlpPlugin)
add_subdirectory(plugins/estimator_direct)
add_subdirectory(plugins/estimator_pathtrace)
if(ILP_BUILD_OPENCL)
  add_subdirectory(plugins/estimator_opencl)
endif()
add_subdirectory(cli)

if(ILP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ILP_BUILD_BENCH)
  add_subdirectory(bench)
endif()
