# A third-party estimator plugin, built against an installed libilp's plugin SDK only
# (headers; nothing of libilp is linked):
#   cmake -S . -B build -DCMAKE_PREFIX_PATH=<ilp prefix> && cmake --build build
#   ILP_PLUGIN_PATH=$PWD/build/plugins ilp estimators
#   ILP_PLUGIN_PATH=$PWD/build/plugins ilp check-estimator unshadowed
#   cmake --install build --prefix <ilp prefix>   # -> <prefix>/lib/ilp/plugins, found by default
cmake_minimum_required(VERSION 3.16)
project(ilp_estimator_unshadowed LANGUAGES CXX)

find_package(ilp 0.1 CONFIG REQUIRED)
find_package(Threads REQUIRED)

# Hidden visibility, no "lib" prefix, output in build/plugins, installed into lib/ilp/plugins.
ilp_add_estimator_plugin(estimator_unshadowed SOURCES unshadowed_estimator.cpp
  LIBRARIES Threads::Threads)
target_compile_options(estimator_unshadowed PRIVATE -Wall -Wextra)

# The same without the helper, for build systems that want no ilp CMake code:
#   add_library(estimator_unshadowed MODULE unshadowed_estimator.cpp)
#   target_link_libraries(estimator_unshadowed PRIVATE ilp::plugin_sdk)
#   set_target_properties(estimator_unshadowed PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden
#                         VISIBILITY_INLINES_HIDDEN ON)
