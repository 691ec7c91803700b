if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/direct_estimator.cpp")
  ilp_add_estimator_plugin(estimator_direct SOURCES direct_estimator.cpp LIBRARIES ilp_plugin_embree Threads::Threads)
endif()
