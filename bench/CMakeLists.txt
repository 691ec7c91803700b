# Benchmark programs: each prints figures and ratios measured side by side in one run. A program
# that times internal stages (it includes headers from libilp/src, see cmake/IlpUsesInternals.cmake)
# links the library's objects; the others link libilp.so, as a host does.
include(IlpUsesInternals)
# ILP_BENCH_OPTIMIZATION: an optimisation flag for the benchmark programs' own code only (empty:
# the build type's). scripts/test.sh builds them at -Og: the test suite only smoke-runs a few of
# them, whose time is spent in libilp (built at the build type's level), and -Og halves their
# compile. A build that is used to take measurements leaves it empty.
set(ILP_BENCH_OPTIMIZATION "" CACHE STRING "Optimisation flag for the benchmark programs' own code (e.g. -Og); empty: the build type's")
file(GLOB ILP_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(src ${ILP_BENCH_SOURCES})
  get_filename_component(stem ${src} NAME_WE)
  add_executable(${stem} ${src})
  ilp_uses_internals("${src}" "${CMAKE_CURRENT_SOURCE_DIR}" internal)
  if(internal)
    target_link_libraries(${stem} PRIVATE ilp_objects)
    target_include_directories(${stem} PRIVATE ${PROJECT_SOURCE_DIR}/libilp/src)
  else()
    target_link_libraries(${stem} PRIVATE ilp::ilp embree Eigen3::Eigen nlohmann_json::nlohmann_json)
  endif()
  target_compile_definitions(${stem} PRIVATE ILP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ILP_SHARED_SCENES="${PROJECT_SOURCE_DIR}/../shared/scenes")
  ilp_set_warnings(${stem})
  if(ILP_BENCH_OPTIMIZATION)
    target_compile_options(${stem} PRIVATE ${ILP_BENCH_OPTIMIZATION})
  endif()
endforeach()
