# Benchmark programs: each prints figures and ratios measured side by side in one run.
file(GLOB ILP_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
foreach(src ${ILP_BENCH_SOURCES})
  get_filename_component(stem ${src} NAME_WE)
  add_executable(${stem} ${src})
  target_link_libraries(${stem} PRIVATE ilp::ilp embree Eigen3::Eigen nlohmann_json::nlohmann_json)
  target_include_directories(${stem} PRIVATE ${PROJECT_SOURCE_DIR}/libilp/src)
  target_compile_definitions(${stem} PRIVATE ILP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ILP_SHARED_SCENES="${PROJECT_SOURCE_DIR}/../shared/scenes")
  ilp_set_warnings(${stem})
endforeach()
