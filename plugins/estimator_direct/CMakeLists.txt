if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/direct_estimator.cpp")
  ilp_add_estimator_plugin(estimator_direct SOURCES direct_estimator.cpp LIBRARIES embree Threads::Threads)
endif()
