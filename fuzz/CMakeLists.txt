# libFuzzer targets, built with clang by scripts/fuzz.sh in their own build folder (never part of
# the normal build). A top-level project of its own: it compiles only the libilp sources that the
# fuzzed readers consist of (scene readers, goal parser, design reader), with libFuzzer's coverage
# instrumentation and ASan + UBSan, so a fuzz build is quick and does not wait for the rest of
# the library (or its third-party ray tracer) to build.
cmake_minimum_required(VERSION 3.21)
project(ilp_fuzz LANGUAGES C CXX)

if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): CXX=clang++-14 cmake -S fuzz ...")
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(OpenMesh REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

set(ILP_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/..")
add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                    -fno-omit-frame-pointer -g)
add_link_options(-fsanitize=address,undefined)

file(GLOB ILP_FUZZ_SCENE_SOURCES CONFIGURE_DEPENDS "${ILP_ROOT}/libilp/src/scene/*.cpp")
file(GLOB ILP_FUZZ_PHOTOMETRY_SOURCES CONFIGURE_DEPENDS "${ILP_ROOT}/libilp/src/luminaire/*.cpp")
add_library(ilp_fuzz_readers STATIC ${ILP_FUZZ_SCENE_SOURCES} ${ILP_FUZZ_PHOTOMETRY_SOURCES}
  "${ILP_ROOT}/libilp/src/goal/goal_parse.cpp"
  "${ILP_ROOT}/libilp/src/goal/json_lines.cpp"
  "${ILP_ROOT}/libilp/src/goal/name_list.cpp"
  "${ILP_ROOT}/libilp/src/core/json_guard.cpp"
  "${ILP_ROOT}/libilp/src/core/input_file.cpp"
  "${ILP_ROOT}/libilp/src/output/design_json.cpp"
  "${ILP_ROOT}/libilp/src/output/atomic_file.cpp")
# The public headers include the generated ilp/export.hpp (libilp/CMakeLists.txt): here the
# readers are a static library, so ILP_API is empty (ILP_STATIC_DEFINE).
include(GenerateExportHeader)
generate_export_header(ilp_fuzz_readers BASE_NAME ILP EXPORT_MACRO_NAME ILP_API
  EXPORT_FILE_NAME "${CMAKE_CURRENT_BINARY_DIR}/include/ilp/export.hpp")
target_compile_definitions(ilp_fuzz_readers PUBLIC ILP_STATIC_DEFINE)
target_include_directories(ilp_fuzz_readers PUBLIC "${ILP_ROOT}/libilp/include" "${ILP_ROOT}/libilp/src"
  "${CMAKE_CURRENT_BINARY_DIR}/include")
target_link_libraries(ilp_fuzz_readers PUBLIC OpenMeshCore nlohmann_json::nlohmann_json)

foreach(target fuzz_goal fuzz_obj fuzz_ply fuzz_nesting fuzz_photometry)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE ilp_fuzz_readers)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
