// The default plugin folder of a program that links libilp's objects itself (this driver,
// ilp_tests_internal, and the benchmarks of internal stages) rather than libilp.so: dladdr then
// names the program, and the registry must still find the build tree's plugins.
#include <doctest/doctest.h>

#include <filesystem>
#include <string>

#include "estimator/plugin_module.hpp"  // internal: puts this file in ilp_tests_internal
#include "ilp/estimator.hpp"

TEST_CASE("plugin: a program carrying libilp's objects finds the build tree's plugins by default") {
    const std::string folder = ilp::PluginRegistry::default_plugin_folder();
    CHECK(std::filesystem::equivalent(folder, ILP_BUILD_PLUGIN_DIR));
    ilp::PluginRegistry reg({}, false, true);
    bool direct = false;
    for (const auto& r : reg.records()) direct = direct || (r.usable && r.info.name == "direct");
    CHECK(direct);
}
