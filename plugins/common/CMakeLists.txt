# ilp_plugin_embree: what the in-tree Embree plugins (estimator_direct, estimator_pathtrace) share:
# an Embree device with an error callback, the triangle BVH of a scene descriptor, and one
# occlusion ray. A static library inside the plugins (position-independent, hidden, linked into
# each module); not installed: third-party plugins see only the header-only SDK.
add_library(ilp_plugin_embree STATIC embree_scene_builder.cpp)
target_include_directories(ilp_plugin_embree PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(ilp_plugin_embree PUBLIC ilp::plugin_sdk embree)
set_target_properties(ilp_plugin_embree PROPERTIES
  POSITION_INDEPENDENT_CODE ON CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON)
ilp_set_warnings(ilp_plugin_embree)

# ilp_plugin_common: the header-only part (morton_order.hpp), with no Embree dependency, for
# plugins that trace their own rays (estimator_opencl).
add_library(ilp_plugin_common INTERFACE)
target_include_directories(ilp_plugin_common INTERFACE "${CMAKE_CURRENT_SOURCE_DIR}")
