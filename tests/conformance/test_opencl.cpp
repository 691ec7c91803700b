// estimator_opencl against estimator_direct (Embree), entry by entry: the two compute the same
// unit-flux direct irradiance with the same shadow-segment convention, so they may differ only
// where a shadow ray grazes geometry (visibility) and by float rounding (values).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "bench_inputs.hpp"  // bench/: the inputs bench_opencl measures
#include "ilp/error.hpp"
#include "support/temp_dir.hpp"
#include "ilp/estimator.hpp"
#include "ilp/scene.hpp"

namespace fs = std::filesystem;

namespace {

using ilp::bench::Inputs;
using ilp::bench::sample_inputs;

constexpr float kInvFourPi = 0.0795774715459476679f;

using ilp::test::error_of;

const ilp::PluginRegistry& registry() {
    static ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    return reg;
}

bool has_plugin(const std::string& name) {
    for (const auto& r : registry().records())
        if (r.usable && r.info.name == name) return true;
    return false;
}

// The OpenCL estimator, or null (with a MESSAGE) where this machine has no OpenCL platform or
// the plugin was not built: a missing runtime is an environment fact, not a failure.
std::unique_ptr<ilp::RadianceEstimator> make_opencl(const ilp::EstimatorOptions& options = {}) {
    if (!has_plugin("opencl")) {
        MESSAGE("estimator_opencl not built (ILP_BUILD_OPENCL=OFF or OpenCL missing): skipped");
        return nullptr;
    }
    try {
        return registry().create("opencl", options);
    } catch (const ilp::Error& e) {
        std::string what = e.what();
        if (what.find("no OpenCL platform") != std::string::npos ||
            what.find("none has a device") != std::string::npos) {
            MESSAGE("no OpenCL device on this machine: skipped (" << what << ")");
            return nullptr;
        }
        throw;
    }
}

std::unique_ptr<ilp::RadianceEstimator> make_direct() {
    if (!has_plugin("direct")) {
        MESSAGE("estimator_direct not built: conformance skipped");
        return nullptr;
    }
    return registry().create("direct");
}

// Byte equality (== on floats would let -0 equal +0 and make NaN unequal to itself).
bool same_bytes(const std::vector<float>& a, const std::vector<float>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

// Appends an axis-aligned box (12 triangles).
void add_box(std::vector<ilp::Vec3>& p, std::vector<ilp::Triangle>& t, ilp::Vec3 lo, ilp::Vec3 hi) {
    uint32_t b = uint32_t(p.size());
    for (int i = 0; i < 8; ++i)
        p.push_back({(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z});
    const uint32_t q[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
    for (const auto& f : q) {
        t.push_back({{b + f[0], b + f[1], b + f[2]}, 0, 0});
        t.push_back({{b + f[0], b + f[2], b + f[3]}, 0, 0});
    }
}

void add_quad(std::vector<ilp::Vec3>& p, std::vector<ilp::Triangle>& t, ilp::Vec3 a, ilp::Vec3 b,
              ilp::Vec3 c, ilp::Vec3 d) {
    uint32_t i = uint32_t(p.size());
    p.insert(p.end(), {a, b, c, d});
    t.push_back({{i, i + 1, i + 2}, 0, 0});
    t.push_back({{i, i + 2, i + 3}, 0, 0});
}

// Two rooms side by side (x in [0,4] and [4,8], z in [0,3], height 2.5), joined by a doorway in
// the wall at x = 4, with a table, a pillar, a hanging panel and a cabinet: every kind of
// occlusion the solver meets (through a door, under a table, behind a pillar).
ilp::Scene two_rooms() {
    std::vector<ilp::Vec3> p;
    std::vector<ilp::Triangle> t;
    const float H = 2.5f;
    add_quad(p, t, {0, 0, 0}, {8, 0, 0}, {8, 0, 3}, {0, 0, 3});      // floor
    add_quad(p, t, {0, H, 0}, {0, H, 3}, {8, H, 3}, {8, H, 0});      // ceiling
    add_quad(p, t, {0, 0, 0}, {0, H, 0}, {8, H, 0}, {8, 0, 0});      // z = 0 wall
    add_quad(p, t, {0, 0, 3}, {8, 0, 3}, {8, H, 3}, {0, H, 3});      // z = 3 wall
    add_quad(p, t, {0, 0, 0}, {0, 0, 3}, {0, H, 3}, {0, H, 0});      // x = 0 wall
    add_quad(p, t, {8, 0, 0}, {8, H, 0}, {8, H, 3}, {8, 0, 3});      // x = 8 wall
    // Dividing wall at x = 4 with a doorway z in [1.2, 2.0], y in [0, 2.0].
    add_quad(p, t, {4, 0, 0}, {4, H, 0}, {4, H, 1.2f}, {4, 0, 1.2f});
    add_quad(p, t, {4, 0, 2.0f}, {4, H, 2.0f}, {4, H, 3}, {4, 0, 3});
    add_quad(p, t, {4, 2.0f, 1.2f}, {4, H, 1.2f}, {4, H, 2.0f}, {4, 2.0f, 2.0f});
    add_box(p, t, {1.0f, 0.70f, 0.8f}, {2.6f, 0.75f, 2.0f});   // table top
    add_box(p, t, {1.05f, 0, 0.85f}, {1.1f, 0.7f, 0.9f});      // a table leg
    add_box(p, t, {5.8f, 0, 1.3f}, {6.2f, H, 1.7f});           // pillar
    add_box(p, t, {5.0f, 1.6f, 0.2f}, {7.5f, 1.65f, 0.9f});    // hanging panel
    add_box(p, t, {3.0f, 0, 2.4f}, {3.9f, 1.8f, 2.95f});       // cabinet
    return ilp::Scene::from_triangles(std::move(p), std::move(t), {}, {});
}

std::vector<float> run(ilp::RadianceEstimator& e, const ilp::Scene& scene, const Inputs& in) {
    e.set_scene(scene);
    e.set_sensors(in.sensors);
    std::vector<float> out(in.lights.size() * in.sensors.size() * 3, -1.0f);
    e.estimate(in.lights.data(), in.lights.size(), 0, in.sensors.size(), out.data(), nullptr);
    return out;
}

struct Agreement {
    size_t entries = 0, lit = 0, visibility_differs = 0, value_mismatch = 0;
    double max_relative = 0;
    double differs_fraction() const { return entries ? double(visibility_differs) / double(entries) : 0; }
};

// Compares two blocks entry by entry (channel 0; the channels are checked equal separately).
Agreement compare(const std::vector<float>& ref, const std::vector<float>& got) {
    Agreement a;
    for (size_t i = 0; i < ref.size(); i += 3) {
        ++a.entries;
        bool r = ref[i] > 0, g = got[i] > 0;
        if (r != g) {
            ++a.visibility_differs;
            continue;
        }
        if (!r) continue;
        ++a.lit;
        double rel = std::fabs(double(got[i]) - ref[i]) / ref[i];
        a.max_relative = std::max(a.max_relative, rel);
        if (rel > 1e-4) ++a.value_mismatch;
    }
    return a;
}

void check_conformance(const ilp::Scene& scene, const Inputs& in, const std::string& label,
                       double min_lit, double max_lit) {
    auto ocl = make_opencl();
    auto direct = make_direct();
    if (!ocl || !direct) return;
    std::vector<float> ref = run(*direct, scene, in);
    std::vector<float> got = run(*ocl, scene, in);
    REQUIRE(got.size() == ref.size());
    size_t bad_channels = 0, negative = 0;
    for (size_t i = 0; i < got.size(); i += 3) {
        if (got[i] != got[i + 1] || got[i] != got[i + 2]) ++bad_channels;
        if (!(got[i] >= 0.0f)) ++negative;  // also catches the -1 fill: every entry written
    }
    CHECK(bad_channels == 0);
    CHECK(negative == 0);
    // Both traversals, whichever `auto` picked for this scene: the same bytes.
    for (const char* traversal : {"packet", "ray"}) {
        CAPTURE(traversal);
        auto forced = make_opencl({{"traversal", traversal}});
        REQUIRE(forced);
        CHECK(same_bytes(run(*forced, scene, in), got));
    }
    Agreement a = compare(ref, got);
    MESSAGE(label << ": " << scene.triangle_count() << " triangles, " << in.lights.size() << " lights x "
                  << in.sensors.size() << " sensors; lit " << a.lit << " of " << a.entries
                  << ", visibility differs in " << a.visibility_differs << " ("
                  << 100.0 * a.differs_fraction() << " %), max relative difference where both lit "
                  << a.max_relative);
    CHECK(a.differs_fraction() < 0.005);
    CHECK(a.value_mismatch == 0);
    CHECK(a.max_relative <= 1e-4);
    // The scene must actually exercise occlusion, or agreement proves little.
    double lit = double(a.lit) / double(a.entries);
    CHECK(lit >= min_lit);
    CHECK(lit <= max_lit);
}

}  // namespace

TEST_CASE("opencl: analytic irradiance above a floor, and a blocker that casts a shadow") {
    std::vector<ilp::Vec3> p;
    std::vector<ilp::Triangle> t;
    add_quad(p, t, {-10, 0, -10}, {-10, 0, 10}, {10, 0, 10}, {10, 0, -10});
    add_quad(p, t, {2, 1, -1}, {2, 1, 1}, {4, 1, 1}, {4, 1, -1});  // blocker over x in [2,4]
    ilp::Scene scene = ilp::Scene::from_triangles(p, t, {}, {});
    auto e = make_opencl();
    if (!e) return;
    e->set_scene(scene);
    // Sensors 1e-3 above the floor; the last faces down (sees the light from behind: 0).
    std::vector<ilp::SensorPoint> s = {{{0, 1e-3f, 0}, {0, 1, 0}},
                                       {{1.5f, 1e-3f, 0}, {0, 1, 0}},
                                       {{3, 1e-3f, 0}, {0, 1, 0}},
                                       {{0, 1e-3f, 0}, {0, -1, 0}}};
    e->set_sensors(s);
    REQUIRE(e->sensor_count() == 4);
    // Light 0 above the origin; light 1 above the blocker.
    std::vector<ilp::Vec3> lights = {{0, 2, 0}, {3, 2, 0}};
    std::vector<float> out(2 * 4 * 3, -1.0f), err(2 * 4 * 3, -1.0f);
    e->estimate(lights.data(), 2, 0, 4, out.data(), err.data());
    auto expected = [&](ilp::Vec3 light, ilp::Vec3 x) {
        ilp::Vec3 w = light - x;
        float d = ilp::length(w);
        return kInvFourPi * (w.y / d) / (d * d);
    };
    auto at = [&](size_t l, size_t k) { return out[(l * 4 + k) * 3]; };
    CHECK(at(0, 0) == doctest::Approx(expected(lights[0], s[0].position)).epsilon(1e-6));
    CHECK(at(0, 1) == doctest::Approx(expected(lights[0], s[1].position)).epsilon(1e-6));
    // (3, 0, 0) -> (0, 2, 0) crosses y = 1 at x = 1.5, beside the blocker: lit.
    CHECK(at(0, 2) == doctest::Approx(expected(lights[0], s[2].position)).epsilon(1e-6));
    CHECK(at(0, 3) == 0.0f);  // faces away from the light
    // (0, 0, 0) -> (3, 2, 0) crosses y = 1 at x = 1.5: lit; from x = 1.5 it crosses at 2.25 and
    // from x = 3 straight up: both in the blocker's shadow.
    CHECK(at(1, 0) == doctest::Approx(expected(lights[1], s[0].position)).epsilon(1e-6));
    CHECK(at(1, 1) == 0.0f);
    CHECK(at(1, 2) == 0.0f);
    CHECK(at(1, 3) == 0.0f);
    for (size_t i = 0; i < out.size(); i += 3) {
        CHECK(out[i + 1] == out[i]);
        CHECK(out[i + 2] == out[i]);
    }
    for (float v : err) CHECK(v == 0.0f);
}

TEST_CASE("opencl: lights behind every sensor of a tile, in their plane, and in front of some") {
    // A work-item sets up its tile's eight rays toward a light together (kernels/contribution.cl)
    // and skips the tile when the light is behind all of them; a partial tile repeats its last
    // sensor in the unused lanes. 11 sensors (a full tile and a partial one), up-facing except
    // sensors 3 and 9, and lights below the floor, in the sensors' plane, and above.
    std::vector<ilp::Vec3> p;
    std::vector<ilp::Triangle> t;
    add_quad(p, t, {-10, 0, -10}, {-10, 0, 10}, {10, 0, 10}, {10, 0, -10});
    ilp::Scene scene = ilp::Scene::from_triangles(p, t, {}, {});
    auto e = make_opencl();
    if (!e) return;
    e->set_scene(scene);
    std::vector<ilp::SensorPoint> s;
    for (int k = 0; k < 11; ++k)
        s.push_back({{float(k) - 5.0f, 1e-3f, 0.5f * float(k % 3)}, {0, (k == 3 || k == 9) ? -1.0f : 1.0f, 0}});
    e->set_sensors(s);
    // Below the floor (it blocks the down-facing sensors' rays), in the plane y = 1e-3, above.
    std::vector<ilp::Vec3> lights = {{0, -2, 0}, {20, 1e-3f, 0}, {1, 3, -1}};
    std::vector<float> out(lights.size() * s.size() * 3, -1.0f);
    e->estimate(lights.data(), lights.size(), 0, s.size(), out.data(), nullptr);
    for (size_t l = 0; l < lights.size(); ++l)
        for (size_t k = 0; k < s.size(); ++k) {
            CAPTURE(l);
            CAPTURE(k);
            const float* v = &out[(l * s.size() + k) * 3];
            const ilp::Vec3 w = lights[l] - s[k].position;
            const float d = ilp::length(w), cos = ilp::dot(s[k].normal, w) / d;
            const float expected = l == 2 && cos > 0 ? kInvFourPi * cos / (d * d) : 0.0f;
            if (expected == 0.0f) CHECK(v[0] == 0.0f);
            else CHECK(v[0] == doctest::Approx(expected).epsilon(1e-6));
            CHECK(v[1] == v[0]);
            CHECK(v[2] == v[0]);
        }
}

TEST_CASE("opencl: shadow rays through shared edges and vertices do not leak") {
    // A blocker at y = 1 made of a fan of 8 triangles around its centre plus a diagonal-split
    // quad: rays straight down through the fan's centre vertex, along its spokes and along the
    // quad's diagonal hit exactly the shared edges, where a non-watertight test can miss both.
    std::vector<ilp::Vec3> p = {{0, 1, 0}};
    std::vector<ilp::Triangle> t;
    const int n = 8;
    for (int i = 0; i < n; ++i) {
        float a = float(i) * 6.2831853f / n;
        p.push_back({std::cos(a), 1, std::sin(a)});
    }
    for (int i = 0; i < n; ++i) t.push_back({{0, uint32_t(1 + i), uint32_t(1 + (i + 1) % n)}, 0, 0});
    add_quad(p, t, {3, 1, -1}, {3, 1, 1}, {5, 1, 1}, {5, 1, -1});  // diagonal from (3,-1) to (5,1)
    add_quad(p, t, {-10, 0, -10}, {-10, 0, 10}, {10, 0, 10}, {10, 0, -10});
    ilp::Scene scene = ilp::Scene::from_triangles(p, t, {}, {});
    auto e = make_opencl();
    if (!e) return;
    e->set_scene(scene);
    std::vector<ilp::SensorPoint> sensors;
    std::vector<ilp::Vec3> lights;
    // Vertical pairs: light k straight above sensor k.
    auto add_pair = [&](float x, float z) {
        sensors.push_back({{x, 1e-3f, z}, {0, 1, 0}});
        lights.push_back({x, 2, z});
    };
    add_pair(0, 0);
    for (int i = 0; i < n; ++i) {
        float a = float(i) * 6.2831853f / n;
        for (float r : {0.1f, 0.37f, 0.5f, 0.83f}) add_pair(r * std::cos(a), r * std::sin(a));
    }
    for (int i = 1; i < 40; ++i) add_pair(3 + 2 * float(i) / 40, -1 + 2 * float(i) / 40);
    e->set_sensors(sensors);
    std::vector<float> out(lights.size() * sensors.size() * 3);
    e->estimate(lights.data(), lights.size(), 0, sensors.size(), out.data(), nullptr);
    size_t leaks = 0;
    for (size_t k = 0; k < lights.size(); ++k)
        if (out[(k * sensors.size() + k) * 3] != 0.0f) ++leaks;
    CHECK_MESSAGE(leaks == 0, leaks << " of " << lights.size() << " edge/vertex rays leaked");
}

TEST_CASE("conformance: opencl matches direct on two rooms with occluders") {
    ilp::Scene scene = two_rooms();
    Inputs in = sample_inputs(scene, 200, 300, 7);
    check_conformance(scene, in, "two rooms", 0.2, 0.8);
}

TEST_CASE("conformance: opencl matches direct on demo/apartment.obj") {
    std::string path = std::string(ILP_SOURCE_DIR) + "/demo/apartment.obj";
    if (!fs::exists(path)) {
        MESSAGE(path << " not present: skipped");
        return;
    }
    ilp::Scene scene = ilp::Scene::load(path);
    Inputs in = sample_inputs(scene, 200, 300, 11);
    check_conformance(scene, in, "demo/apartment.obj", 0.02, 0.98);
}

TEST_CASE("conformance: opencl matches direct on every shared scene") {
    fs::path root = ILP_SHARED_SCENES;
    if (!fs::is_directory(root)) {
        MESSAGE("shared scenes folder " << root.string() << " absent: skipped");
        return;
    }
    std::vector<fs::path> objs;
    for (const auto& dir : fs::directory_iterator(root)) {
        if (!dir.is_directory()) continue;
        for (const auto& f : fs::directory_iterator(dir.path()))
            if (f.path().extension() == ".obj") objs.push_back(f.path());
    }
    std::sort(objs.begin(), objs.end());
    if (objs.empty()) MESSAGE("no .obj under " << root.string() << ": skipped");
    for (const auto& obj : objs) {
        CAPTURE(obj.string());
        ilp::Scene scene = ilp::Scene::load(obj.string());
        Inputs in = sample_inputs(scene, 200, 300, 13);
        check_conformance(scene, in, obj.filename().string(), 0.01, 0.99);
    }
}

TEST_CASE("conformance: opencl matches direct on degenerate geometry") {
    // What stresses a BVH builder rather than a traversal: 2,000 coincident triangles (no split
    // can separate them: one huge leaf), zero-area slivers, and a chain of 480 triangles at
    // x = 2^(-i/4), sizes shrinking alike (binned SAH peels only a few off per level: a binary
    // tree ~40 levels deep, where scenes of 270k triangles need 25).
    std::vector<ilp::Vec3> p;
    std::vector<ilp::Triangle> t;
    add_quad(p, t, {-4, 0, -4}, {-4, 0, 4}, {4, 0, 4}, {4, 0, -4});  // floor, for the sensors
    for (int i = 0; i < 2000; ++i) {
        uint32_t b = uint32_t(p.size());
        p.insert(p.end(), {{-1, 1, -1}, {1, 1, -1}, {0, 1, 1}});
        t.push_back({{b, b + 1, b + 2}, 0, 0});
    }
    for (int i = 0; i < 64; ++i) {  // slivers: collinear or repeated vertices
        uint32_t b = uint32_t(p.size());
        float x = -3 + 0.1f * float(i);
        p.insert(p.end(), {{x, 0.5f, -3}, {x, 1.5f, -3}, {x, 2.5f, -3}});
        t.push_back({{b, b + 1, b + 2}, 0, 0});
        t.push_back({{b, b, b + 1}, 0, 0});
    }
    for (int i = 0; i < 480; ++i) {
        uint32_t b = uint32_t(p.size());
        float x = std::pow(2.0f, -float(i) / 4.0f), w = 0.3f * x;
        p.insert(p.end(), {{x, 0.5f, -w}, {x, 0.5f + w, w}, {x, 0.5f - w, w}});
        t.push_back({{b, b + 1, b + 2}, 0, 0});
    }
    add_quad(p, t, {-4, 3, -4}, {4, 3, -4}, {4, 3, 4}, {-4, 3, 4});  // ceiling bounds the lights
    ilp::Scene scene = ilp::Scene::from_triangles(std::move(p), std::move(t), {}, {});
    Inputs in = sample_inputs(scene, 200, 300, 5);
    check_conformance(scene, in, "degenerate geometry", 0.2, 0.95);
}

TEST_CASE("opencl: results are identical across runs, block tilings and work-group sizes") {
    ilp::Scene scene = two_rooms();
    Inputs in = sample_inputs(scene, 53, 97, 3);
    for (const char* traversal : {"packet", "ray"}) {
    CAPTURE(traversal);
    auto e = make_opencl({{"traversal", traversal}});
    if (!e) return;
    std::vector<float> whole = run(*e, scene, in);
    std::vector<float> again = run(*e, scene, in);
    CHECK(whole == again);

    // Odd tiles: 7 lights at a time, sensors split at 0, 13, 60, 97.
    const size_t ns = in.sensors.size();
    std::vector<float> tiled(whole.size(), -1.0f);
    const size_t cuts[] = {0, 13, 60, ns};
    for (size_t l0 = 0; l0 < in.lights.size(); l0 += 7) {
        size_t nl = std::min<size_t>(7, in.lights.size() - l0);
        for (int c = 0; c < 3; ++c) {
            size_t s0 = cuts[c], s1 = cuts[c + 1];
            std::vector<float> block(nl * (s1 - s0) * 3);
            e->estimate(in.lights.data() + l0, nl, s0, s1, block.data(), nullptr);
            for (size_t l = 0; l < nl; ++l)
                std::copy_n(&block[l * (s1 - s0) * 3], (s1 - s0) * 3, &tiled[((l0 + l) * ns + s0) * 3]);
        }
    }
    CHECK(tiled == whole);

    // A work-item's rays try the occluders of its earlier rays first (kernels/bvh_occlusion.cl):
    // the neighbouring sensor's toward the same light, the same sensor's toward the light before
    // (a packet: its tile's last occluder, kernels/bvh_packet.cl). One sensor per call leaves the
    // first empty on every ray, one light per call the second; neither may change an entry.
    std::vector<float> by_sensor(whole.size(), -1.0f), by_light(whole.size(), -1.0f);
    std::vector<float> column(in.lights.size() * 3);
    for (size_t s = 0; s < ns; ++s) {
        e->estimate(in.lights.data(), in.lights.size(), s, s + 1, column.data(), nullptr);
        for (size_t l = 0; l < in.lights.size(); ++l) std::copy_n(&column[l * 3], 3, &by_sensor[(l * ns + s) * 3]);
    }
    CHECK(by_sensor == whole);
    for (size_t l = 0; l < in.lights.size(); ++l)
        e->estimate(in.lights.data() + l, 1, 0, ns, &by_light[l * ns * 3], nullptr);
    CHECK(by_light == whole);

    auto e16 = make_opencl({{"work_group", "16"}, {"traversal", traversal}});
    REQUIRE(e16);
    CHECK(run(*e16, scene, in) == whole);
    }
}

TEST_CASE("opencl: a block large enough to be mapped equals the same entries read back in small calls") {
    // read_output maps launches above 256 KiB of output and reads smaller ones into a staging
    // vector: 400 lights x 300 sensors (480,000 bytes) take the first path, one light per call
    // (1,200 bytes) the second.
    ilp::Scene scene = two_rooms();
    Inputs in = sample_inputs(scene, 400, 300, 17);
    auto e = make_opencl();
    if (!e) return;
    const std::vector<float> whole = run(*e, scene, in);
    const size_t ns = in.sensors.size();
    std::vector<float> by_light(whole.size(), -1.0f);
    for (size_t l = 0; l < in.lights.size(); ++l)
        e->estimate(in.lights.data() + l, 1, 0, ns, &by_light[l * ns * 3], nullptr);
    CHECK(same_bytes(by_light, whole));
    size_t lit = 0;
    for (size_t i = 0; i < whole.size(); i += 3) lit += whole[i] > 0;
    CHECK(lit > whole.size() / 30);  // a block with light in it, not zeros both ways
}

TEST_CASE("opencl: a device that does not exist is a clear error listing the devices") {
    if (!make_opencl()) return;
    std::string err = error_of([] { registry().create("opencl", {{"device", "nonexistent"}}); });
    MESSAGE(err);
    CHECK(err.find("device=nonexistent") != std::string::npos);
    CHECK(err.find("devices seen") != std::string::npos);
    CHECK(err.find("platform 0") != std::string::npos);
    err = error_of([] { registry().create("opencl", {{"platform", "99"}}); });
    CHECK(err.find("platform=99") != std::string::npos);
    err = error_of([] { registry().create("opencl", {{"type", "quantum"}}); });
    CHECK(err.find("type=quantum") != std::string::npos);
    err = error_of([] { registry().create("opencl", {{"work_group", "100000000"}}); });
    CHECK(err.find("work_group") != std::string::npos);
    err = error_of([] { registry().create("opencl", {{"traversal", "sideways"}}); });
    CHECK(err.find("traversal=sideways") != std::string::npos);
    err = error_of([] { registry().create("opencl", {{"devcie", "0"}}); });
    CHECK(err.find("unknown option 'devcie'") != std::string::npos);
}

TEST_CASE("opencl: a kernel that fails to build reports the build log") {
    if (!make_opencl()) return;
    std::string err = error_of([] { registry().create("opencl", {{"inject_build_error", "1"}}); });
    MESSAGE(err);
    CHECK(err.find("kernel build failed") != std::string::npos);
    CHECK(err.find("build log") != std::string::npos);
    // The log itself, pointing at the injected line, not just a status code.
    CHECK(err.find("inject_build_error") != std::string::npos);
    CHECK(err.find("error") != std::string::npos);
}

TEST_CASE("opencl: describe lists the devices it sees") {
    if (!make_opencl()) return;
    std::string details;
    for (const auto& r : registry().records())
        if (r.info.name == "opencl") details = r.info.details;
    MESSAGE(details);
    CHECK(details.find("platform 0") != std::string::npos);
    CHECK(details.find("device 0") != std::string::npos);
    CHECK(details.find("compute units") != std::string::npos);
    CHECK(details.find("OpenCL") != std::string::npos);
}

TEST_CASE("opencl: calls out of order and bad input are errors, not crashes") {
    auto e = make_opencl();
    if (!e) return;
    ilp::Vec3 light{0, 1, 0};
    float out[3];
    CHECK(error_of([&] { e->estimate(&light, 1, 0, 0, out, nullptr); }).find("set_scene") != std::string::npos);
    e->set_scene(two_rooms());
    e->set_sensors({{{1, 0.01f, 1}, {0, 1, 0}}});
    CHECK(error_of([&] { e->estimate(&light, 1, 0, 2, out, nullptr); }).find("sensor range") != std::string::npos);
    ilp::Vec3 bad{NAN, 1, 0};
    CHECK(!error_of([&] { e->estimate(&bad, 1, 0, 1, out, nullptr); }).empty());
}
