if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/direct_estimator.cpp")
  ilp_add_estimator_plugin(estimator_direct SOURCES direct_estimator.cpp LIBRARIES ilp_plugin_embree Threads::Threads)
endif()
# The packet set-up loops vectorise only when sqrt need not set errno and a division may run
# on a lane that is then discarded (it cannot trap: no trap is ever enabled). Neither flag
# changes a value: IEEE sqrt, division and comparisons round the same either way.
if(TARGET estimator_direct AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(estimator_direct PRIVATE -fno-math-errno -fno-trapping-math)
endif()
