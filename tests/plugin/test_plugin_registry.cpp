// The loader's contract: usable plugins are found in the documented order, and every refused
// file carries the reason a user needs, without crashing the host.
#include <doctest/doctest.h>

#include <cstddef>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "ilp/error.hpp"
#include "support/temp_dir.hpp"
#include "ilp/estimator.hpp"
#include "ilp/plugin_abi.h"
#include "ilp/scene.hpp"

namespace fs = std::filesystem;

namespace {

struct PluginDir : ilp::test::TempDir {
    PluginDir() : ilp::test::TempDir("ilp_plugin_test") {}
};
using ilp::test::error_of;

const ilp::PluginRecord* find_record(const ilp::PluginRegistry& reg, const std::string& file_name) {
    for (const auto& r : reg.records())
        if (fs::path(r.path).filename() == file_name) return &r;
    return nullptr;
}

ilp::Scene floor_scene() {
    return ilp::Scene::from_triangles({{-10, 0, -10}, {10, 0, -10}, {10, 0, 10}, {-10, 0, 10}},
                                      {{{0, 2, 1}, 0, 0}, {{0, 3, 2}, 0, 0}}, {}, {});
}

}  // namespace

TEST_CASE("plugin: direct is found in the build's plugin folder with its table") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    const auto* r = find_record(reg, "estimator_direct.so");
    REQUIRE(r != nullptr);
    CHECK(r->usable);
    CHECK(r->reason.empty());
    CHECK(r->info.name == "direct");
    CHECK(r->info.abi_version == 1u);
    CHECK(!r->info.version.empty());
    CHECK(r->info.details.find("Embree") != std::string::npos);
    REQUIRE(reg.searched_folders().size() == 1);
    CHECK(reg.searched_folders()[0] == ILP_PLUGIN_DIR);
}

TEST_CASE("plugin: the default folder is the plugin folder beside the loaded libilp") {
    const std::string folder = ilp::PluginRegistry::default_plugin_folder();
    CHECK(fs::equivalent(folder, ILP_PLUGIN_DIR));
    ilp::PluginRegistry reg({}, false, true);
    CHECK(find_record(reg, "estimator_direct.so") != nullptr);
    // Naming the default folder explicitly as well must not produce a duplicate refusal.
    ilp::PluginRegistry twice({ILP_PLUGIN_DIR}, false, true);
    size_t direct = 0;
    for (const auto& r : twice.records()) direct += r.info.name == "direct";
    CHECK(direct == 1);
    CHECK(twice.searched_folders().size() == 1);
}

TEST_CASE("plugin: broken fixture plugins are refused, each with its reason") {
    ilp::PluginRegistry reg({ILP_TEST_PLUGIN_DIR}, false, false);

    const auto* abi = find_record(reg, "abi_mismatch.so");
    REQUIRE(abi != nullptr);
    CHECK_FALSE(abi->usable);
    CHECK(abi->reason == "built against plugin ABI 2, this libilp speaks 1");
    CHECK(abi->info.abi_version == 2u);

    // A table shorter than ABI 1's fields is refused; a longer one (fields appended by a later
    // libilp) loads: the minimum is ABI 1's, not this header's sizeof.
    const auto* short_table = find_record(reg, "short_table.so");
    REQUIRE(short_table != nullptr);
    CHECK_FALSE(short_table->usable);
    CHECK(short_table->reason == "entry table is " + std::to_string(offsetof(ilp_plugin_table, estimate)) +
                                     " bytes, ABI 1 needs " +
                                     std::to_string(offsetof(ilp_plugin_table, estimate) + sizeof(void*)));
    const auto* appended = find_record(reg, "appended_table.so");
    REQUIRE(appended != nullptr);
    CHECK(appended->usable);
    CHECK(appended->info.name == "test_appended_table");

    const auto* null_entry = find_record(reg, "null_entry.so");
    REQUIRE(null_entry != nullptr);
    CHECK_FALSE(null_entry->usable);
    CHECK(null_entry->reason.find("declined ABI version 1") != std::string::npos);

    const auto* no_entry = find_record(reg, "no_entry.so");
    REQUIRE(no_entry != nullptr);
    CHECK_FALSE(no_entry->usable);
    CHECK(no_entry->reason.find("no ilp_plugin_entry symbol") != std::string::npos);

    // Plugins that load fine but fail at run time are usable; their failures surface per call.
    const auto* failing = find_record(reg, "failing.so");
    REQUIRE(failing != nullptr);
    CHECK(failing->usable);
    CHECK(failing->info.name == "test_failing");
    CHECK(failing->info.details.rfind("describe() failed: failing fixture cannot describe itself", 0) == 0);
    const auto* nan = find_record(reg, "nan_output.so");
    REQUIRE(nan != nullptr);
    CHECK(nan->usable);
}

TEST_CASE("plugin: a text file with a .so name is refused with the loader's reason") {
    PluginDir dir;
    const std::string fake = dir.path + "/fake.so";
    std::ofstream(fake) << "this is not an ELF file\n";
    std::ofstream(dir.path + "/notes.txt") << "ignored: not a .so\n";
    ilp::PluginRegistry reg({dir.path}, false, false);
    REQUIRE(reg.records().size() == 1);
    const auto& r = reg.records()[0];
    CHECK(r.path == fake);
    CHECK_FALSE(r.usable);
    CHECK(r.reason.rfind("not a loadable shared library: ", 0) == 0);
    CHECK(r.reason.find("fake.so") != std::string::npos);  // dlerror names the file
}

TEST_CASE("plugin: a missing explicit path is recorded, not ignored") {
    ilp::PluginRegistry reg({"/nonexistent/ilp/plugin.so"}, false, false);
    REQUIRE(reg.records().size() == 1);
    CHECK_FALSE(reg.records()[0].usable);
    CHECK(reg.records()[0].reason == "no such file or folder");
}

TEST_CASE("plugin: the first plugin of a name wins, a later copy is refused as a duplicate") {
    PluginDir dir;
    const std::string copy = dir.path + "/my_direct_copy.so";
    fs::copy_file(std::string(ILP_PLUGIN_DIR) + "/estimator_direct.so", copy);
    ilp::PluginRegistry reg({copy, ILP_PLUGIN_DIR}, false, false);
    const auto* first = find_record(reg, "my_direct_copy.so");
    const auto* second = find_record(reg, "estimator_direct.so");
    REQUIRE(first != nullptr);
    REQUIRE(second != nullptr);
    CHECK(first->usable);
    CHECK_FALSE(second->usable);
    CHECK(second->reason == "duplicate plugin name 'direct' (already provided by " + copy + ")");
    auto est = reg.create("direct");
    CHECK(est->info().path == copy);
}

TEST_CASE("plugin: ILP_PLUGIN_PATH folders are searched after explicit paths") {
    const std::string value = std::string("/nonexistent/a:") + ILP_TEST_PLUGIN_DIR;
    setenv("ILP_PLUGIN_PATH", value.c_str(), 1);
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, true, false);
    unsetenv("ILP_PLUGIN_PATH");
    REQUIRE(reg.searched_folders().size() == 3);
    CHECK(reg.searched_folders()[0] == ILP_PLUGIN_DIR);
    CHECK(reg.searched_folders()[1] == "/nonexistent/a");
    CHECK(reg.searched_folders()[2] == ILP_TEST_PLUGIN_DIR);
    CHECK(reg.records().front().info.name == "direct");
    CHECK(find_record(reg, "failing.so") != nullptr);
}

TEST_CASE("plugin: an unknown name is an error listing usable plugins and refused files") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR, ILP_TEST_PLUGIN_DIR}, false, false);
    const std::string msg = error_of([&] { reg.create("raytracer9000"); });
    CHECK(msg.find("no usable estimator plugin named 'raytracer9000'") != std::string::npos);
    CHECK(msg.find("direct") != std::string::npos);
    CHECK(msg.find("test_failing") != std::string::npos);
    CHECK(msg.find("abi_mismatch.so: built against plugin ABI 2, this libilp speaks 1") != std::string::npos);
    CHECK(msg.find("null_entry.so") != std::string::npos);
    CHECK(msg.find(ILP_TEST_PLUGIN_DIR) != std::string::npos);

    ilp::PluginRegistry empty({}, false, false);
    CHECK(error_of([&] { empty.create("direct"); }).find("no usable plugins were found") !=
          std::string::npos);
}

TEST_CASE("plugin: option errors come back with the plugin's message") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    std::string msg = error_of([&] { reg.create("direct", {{"bounces", "2"}}); });
    CHECK(msg.find("estimator direct: unknown option 'bounces' (known: packet, threads)") != std::string::npos);
    msg = error_of([&] { reg.create("direct", {{"threads", "zero"}}); });
    CHECK(msg.find("threads=zero") != std::string::npos);
    CHECK_NOTHROW(reg.create("direct", {{"threads", "3"}}));
}

TEST_CASE("plugin: every failing call becomes an ilp::Error naming the estimator") {
    ilp::PluginRegistry reg({ILP_TEST_PLUGIN_DIR}, false, false);
    CHECK(error_of([&] { reg.create("test_failing"); }) ==
          "estimator test_failing: failing fixture refuses to be created");
    auto est = reg.create("test_failing", {{"create", "ok"}});
    ilp::Scene scene = floor_scene();
    CHECK(error_of([&] { est->set_scene(scene); }) ==
          "estimator test_failing: set_scene: failing fixture: no scene for you");
    CHECK(error_of([&] { est->set_sensors({{{0, 1, 0}, {0, 1, 0}}}); }) ==
          "estimator test_failing: set_sensors: failing fixture: sensors rejected");
    CHECK(est->sensor_count() == 0);
    float out[3];
    ilp::Vec3 light{0, 2, 0};
    // Out-of-order use is caught by the adapter before the plugin sees it.
    CHECK(error_of([&] { est->estimate(&light, 1, 0, 1, out, nullptr); })
              .find("before set_scene") != std::string::npos);
}

TEST_CASE("plugin: NaN or negative output is refused, naming the estimator") {
    ilp::PluginRegistry reg({ILP_TEST_PLUGIN_DIR}, false, false);
    auto est = reg.create("test_nan");
    est->set_scene(floor_scene());
    est->set_sensors({{{0, 0.001f, 0}, {0, 1, 0}}, {{1, 0.001f, 0}, {0, 1, 0}}});
    std::vector<float> out(2 * 2 * 3);
    std::vector<ilp::Vec3> lights = {{0, 2, 0}, {1, 2, 0}};
    std::string msg = error_of([&] { est->estimate(lights.data(), 2, 0, 2, out.data(), nullptr); });
    CHECK(msg.rfind("estimator test_nan: returned NaN (or left an entry unwritten) as irradiance (light 1", 0) == 0);
    CHECK(msg.find("sensor 1 of the block, channel 2") != std::string::npos);
    lights[0].x = 5;
    msg = error_of([&] { est->estimate(lights.data(), 2, 0, 2, out.data(), nullptr); });
    CHECK(msg.rfind("estimator test_nan: returned a negative value", 0) == 0);
    msg = error_of([&] { est->estimate(lights.data(), 2, 1, 3, out.data(), nullptr); });
    CHECK(msg.find("outside the 2 sensors") != std::string::npos);

    // An entry the plugin never writes is caught as well (the adapter NaN-fills the buffer).
    auto skipping = reg.create("test_nan", {{"mode", "skip"}});
    skipping->set_scene(floor_scene());
    skipping->set_sensors({{{0, 0.001f, 0}, {0, 1, 0}}});
    std::fill(out.begin(), out.end(), 1.0f);
    msg = error_of([&] { skipping->estimate(lights.data(), 1, 0, 1, out.data(), nullptr); });
    CHECK(msg.find("left an entry unwritten") != std::string::npos);
    CHECK(msg.find("channel 2") != std::string::npos);
}

TEST_CASE("plugin: a repeated option is refused by the SDK") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    CHECK(error_of([&] { reg.create("direct", {{"threads", "1"}, {"threads", "2"}}); }) ==
          "estimator direct: option 'threads' given more than once");
}

TEST_CASE("plugin: an estimator keeps its module loaded after the registry is gone") {
    std::unique_ptr<ilp::RadianceEstimator> est;
    {
        ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
        est = reg.create("direct");
    }
    est->set_scene(floor_scene());
    est->set_sensors({{{0, 0.001f, 0}, {0, 1, 0}}});
    ilp::Vec3 light{0, 1.001f, 0};
    float e[3] = {-1, -1, -1};
    est->estimate(&light, 1, 0, 1, e, nullptr);
    CHECK(e[0] == doctest::Approx(1.0 / (4.0 * M_PI)).epsilon(1e-5));
    CHECK(est->info().name == "direct");
}

TEST_CASE("plugin: estimator options parse as key=value") {
    CHECK(ilp::parse_estimator_option("threads=4") == std::make_pair(std::string("threads"), std::string("4")));
    CHECK(ilp::parse_estimator_option("device=a=b") == std::make_pair(std::string("device"), std::string("a=b")));
    CHECK(ilp::parse_estimator_option("flag=") == std::make_pair(std::string("flag"), std::string("")));
    CHECK_THROWS_AS(ilp::parse_estimator_option("threads"), ilp::Error);
    CHECK_THROWS_AS(ilp::parse_estimator_option("=4"), ilp::Error);
}
