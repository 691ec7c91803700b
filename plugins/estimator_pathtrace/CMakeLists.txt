# estimator_pathtrace: Monte Carlo global illumination through Embree 3 (see pathtrace_estimator.cpp).
ilp_add_estimator_plugin(estimator_pathtrace
  SOURCES pathtrace_estimator.cpp gather_paths.cpp light_connection.cpp light_paths.cpp path_sharing.cpp path_allocation.cpp embree_scene.cpp
  LIBRARIES ilp_plugin_embree Threads::Threads)
