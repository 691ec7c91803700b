// The host callback table of the plugin ABI (ilp_host_callbacks: cancellation check and log):
// a cancel request stops one long estimate() call of each in-tree plugin from inside, a plugin's
// log lines reach Progress::log, and a plugin cannot pass off a failure as a cancellation.
#include <doctest/doctest.h>

#include <chrono>
#include <cmath>
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "ilp/candidates.hpp"
#include "ilp/contribution.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/plugin.hpp"
#include "ilp/progress.hpp"
#include "ilp/scene.hpp"

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A closed box (10 units a side) with a dividing wall: lights and sensors inside, so that shadow
// rays and paths really are traced.
ilp::Scene box_scene() {
    const std::vector<ilp::Vec3> p = {{0, 0, 0}, {10, 0, 0}, {10, 0, 10}, {0, 0, 10},
                                      {0, 10, 0}, {10, 10, 0}, {10, 10, 10}, {0, 10, 10},
                                      {5, 0, 0}, {5, 6, 0}, {5, 6, 10}, {5, 0, 10}};
    std::vector<ilp::Triangle> t;
    const int quads[][4] = {{0, 1, 2, 3}, {4, 7, 6, 5}, {0, 4, 5, 1}, {3, 2, 6, 7},
                            {0, 3, 7, 4}, {1, 5, 6, 2}, {8, 9, 10, 11}};
    for (const auto& q : quads) {
        t.push_back({{uint32_t(q[0]), uint32_t(q[1]), uint32_t(q[2])}, 0, 0});
        t.push_back({{uint32_t(q[0]), uint32_t(q[2]), uint32_t(q[3])}, 0, 0});
    }
    return ilp::Scene::from_triangles(p, t, {{"walls", ilp::Rgb(0.5f, 0.5f, 0.5f)}}, {});
}

// n sensors on the floor facing up, on a regular grid.
std::vector<ilp::SensorPoint> floor_sensors(size_t n) {
    std::vector<ilp::SensorPoint> s;
    const size_t side = static_cast<size_t>(std::ceil(std::sqrt(double(n))));
    for (size_t i = 0; i < n; ++i) {
        const float x = 0.2f + 9.6f * float(i % side) / float(side), z = 0.2f + 9.6f * float(i / side) / float(side);
        s.push_back({{x, 0.001f, z}, {0, 1, 0}});
    }
    return s;
}

std::vector<ilp::Vec3> ceiling_lights(size_t n) {
    std::vector<ilp::Vec3> l;
    for (size_t i = 0; i < n; ++i) l.push_back({0.5f + 9.0f * float(i % 37) / 37.0f, 9.0f, 0.5f + 9.0f * float(i / 37 % 37) / 37.0f});
    return l;
}

struct Fixture {
    ilp::PluginRegistry registry{{ILP_PLUGIN_DIR, ILP_TEST_PLUGIN_DIR}, false, false};
    ilp::Scene scene = box_scene();

    bool usable(const std::string& name) const {
        for (const auto& r : registry.records())
            if (r.usable && r.info.name == name) return true;
        return false;
    }
    std::unique_ptr<ilp::RadianceEstimator> make(const std::string& name, const ilp::EstimatorOptions& options,
                                                 size_t sensors) const {
        auto e = registry.create(name, options);
        e->set_scene(scene);
        e->set_sensors(floor_sensors(sensors));
        return e;
    }
};

}  // namespace

TEST_CASE("host callbacks: a cancel request stops one estimate() call of each in-tree plugin from inside") {
    Fixture f;
    std::vector<std::string> names = {"direct", "pathtrace"};
    if (f.usable("opencl")) names.push_back("opencl");
    for (const std::string& name : names) {
        CAPTURE(name);
        REQUIRE(f.usable(name));
        const ilp::EstimatorOptions options =
            name == "pathtrace" ? ilp::EstimatorOptions{{"samples", "4"}, {"seed", "3"}} : ilp::EstimatorOptions{};
        const size_t nl = 40, ns = 300;
        auto est = f.make(name, options, ns);
        const std::vector<ilp::Vec3> lights = ceiling_lights(nl);
        std::vector<float> plain(nl * ns * 3), with_progress(nl * ns * 3), out(nl * ns * 3);
        est->estimate(lights.data(), nl, 0, ns, plain.data(), nullptr);
        double lit = 0;
        for (float v : plain) lit += v;
        CHECK(lit > 0);  // the sensors see the lights: there was work to stop

        // A token not set: the callbacks are there and change nothing.
        ilp::CancelToken token;
        ilp::Progress progress;
        progress.cancel = &token;
        est->set_progress(&progress);
        est->estimate(lights.data(), nl, 0, ns, with_progress.data(), nullptr);
        CHECK(with_progress == plain);

        // Set before the call: only the plugin can see it (the adapter calls estimate() as usual),
        // so the Cancelled thrown proves that the plugin asked and stopped.
        token.cancel();
        CHECK_THROWS_AS(est->estimate(lights.data(), nl, 0, ns, out.data(), nullptr), ilp::Cancelled);
        // And it stopped before writing anything: the adapter fills the output with NaN before
        // the call, and every task (direct), every sensor's connections (pathtrace) or the first
        // launch (opencl) asked first.
        size_t written = 0;
        for (float v : out) written += !std::isnan(v);
        CHECK(written == 0);

        // Progress taken back: the same estimator computes again, the same numbers.
        est->set_progress(nullptr);
        est->estimate(lights.data(), nl, 0, ns, out.data(), nullptr);
        CHECK(out == plain);
    }
}

TEST_CASE("host callbacks: cancelling the matrix stops the one long direct call inside it, and takes the progress back") {
    Fixture f;
    REQUIRE(f.usable("direct"));
    // One tile (the whole matrix in one estimate() call) of 1,000 lights x 5,000 sensors: 5M
    // shadow rays, which compute_contributions cannot interrupt between tiles (there is one).
    const size_t nl = 1000, ns = 5000;
    auto est = f.make("direct", {}, ns);
    ilp::SensorSet sensors;
    for (const auto& p : floor_sensors(ns)) {
        ilp::Sensor s;
        s.position = p.position;
        s.normal = p.normal;
        s.target = ilp::Rgb(1, 1, 1);
        sensors.push_back(s);
    }
    const std::vector<ilp::Vec3> lights = ceiling_lights(nl);
    const ilp::CandidateSet candidates =
        ilp::CandidateSet::from_positions(lights, ilp::Bounds{{0, 0, 0}, {10, 10, 10}});
    ilp::ContributionOptions options;
    options.block_lights = nl;
    options.block_sensors = ns;

    // The same tile without cancellation, timed.
    std::vector<float> full(nl * ns * 3);
    const auto t_full = Clock::now();
    est->estimate(lights.data(), nl, 0, ns, full.data(), nullptr);
    const double full_s = seconds_since(t_full);

    // The request comes from the progress callback at fraction 0, after the last poll before the
    // tile: only the plugin, inside its one estimate() call, can see it in time. Without that, the
    // tile would run to its end and the poll after it would throw.
    ilp::CancelToken token;
    ilp::Progress progress;
    progress.cancel = &token;
    progress.callback = [&](const std::string&, double fraction) {
        if (fraction == 0.0) token.cancel();
        return true;
    };
    const auto t0 = Clock::now();
    bool cancelled = false;
    try {
        (void)ilp::compute_contributions(*est, candidates, sensors, options, progress);
    } catch (const ilp::Cancelled&) {
        cancelled = true;
    }
    const double cancelled_s = seconds_since(t0);
    CHECK(cancelled);
    // Stopped at its first task, the call takes a part of the whole tile's time: what is left is
    // the matrix's allocation and the adapter's NaN fill of the output (measured on two busy
    // cores: 0.07 s against 0.26 s).
    INFO("whole tile " << full_s << " s, cancelled tile " << cancelled_s << " s");
    CHECK(cancelled_s < 0.6 * full_s);

    // compute_contributions took its progress back: the token, still set, no longer stops calls.
    std::vector<float> again(nl * ns * 3);
    est->estimate(lights.data(), nl, 0, ns, again.data(), nullptr);
    CHECK(again == full);
}

TEST_CASE("host callbacks: a plugin's log lines reach Progress::log, and an unasked cancellation is a failure") {
    Fixture f;
    REQUIRE(f.usable("test_host_callbacks"));
    auto est = f.make("test_host_callbacks", {}, 3);
    const std::vector<ilp::Vec3> lights = {{1, 2, 3}, {4, 5, 6}};
    std::vector<float> out(2 * 3 * 3);
    std::vector<std::string> lines;
    ilp::Progress progress;
    progress.log = [&](const std::string& line) { lines.push_back(line); };
    est->estimate(lights.data(), 2, 0, 3, out.data(), nullptr);
    CHECK(lines.empty());  // no progress given: the plugin's lines go nowhere
    est->set_progress(&progress);
    est->estimate(lights.data(), 2, 1, 3, out.data(), nullptr);
    REQUIRE(lines.size() == 2);
    CHECK(lines[0] == "estimator test_host_callbacks: block of 2 lights x 2 sensors");
    CHECK(lines[1] == "estimator test_host_callbacks (warning): of 3 sensors set");

    // compute_contributions hands the plugin its progress: the log of its one tile arrives, and a
    // request made after the last poll before the tile is honoured inside the call.
    lines.clear();
    ilp::SensorSet sensors(3);
    for (auto& x : sensors) x.target = ilp::Rgb(1, 1, 1);
    const ilp::CandidateSet two = ilp::CandidateSet::from_positions(lights, ilp::Bounds{{0, 0, 0}, {9, 9, 9}});
    ilp::CancelToken token;
    progress.cancel = &token;
    (void)ilp::compute_contributions(*est, two, sensors, {}, progress);
    REQUIRE(lines.size() == 2);
    CHECK(lines[0] == "estimator test_host_callbacks: block of 2 lights x 3 sensors");
    progress.callback = [&](const std::string&, double fraction) {
        if (fraction == 0.0) token.cancel();
        return true;
    };
    CHECK_THROWS_AS((void)ilp::compute_contributions(*est, two, sensors, {}, progress), ilp::Cancelled);
    CHECK(lines.size() == 4);  // the tile's call ran (and logged) and said cancelled
    progress.cancel = nullptr;
    progress.callback = nullptr;

    // No cancel token at all: a plugin that says "cancelled" is failing, and the host says so.
    auto liar = f.make("test_host_callbacks", {{"unasked_cancel", "1"}}, 3);
    liar->set_progress(&progress);
    bool cancelled = false;
    std::string message;
    try {
        liar->estimate(lights.data(), 2, 0, 3, out.data(), nullptr);
    } catch (const ilp::Cancelled&) {
        cancelled = true;
    } catch (const ilp::Error& e) {
        message = e.what();
    }
    CHECK_FALSE(cancelled);
    CHECK(message == "estimator test_host_callbacks: cancelled, unasked");
}

TEST_CASE("host callbacks: a plugin reads them only where the host's struct_size covers them") {
    ilp_host_callbacks callbacks{};
    callbacks.struct_size = sizeof callbacks;
    callbacks.cancelled = [](void*) { return 1; };
    ilp_estimate_args args{};
    args.host = &callbacks;
    args.struct_size = sizeof args;
    CHECK(ilp::plugin::Host(args).cancelled());
    CHECK_THROWS_AS(ilp::plugin::Host(args).check_cancelled(), ilp::plugin::Failure);
    // An older host's struct ends before `host`: whatever lies there is not read.
    args.struct_size = offsetof(ilp_estimate_args, host);
    CHECK_FALSE(ilp::plugin::Host(args).cancelled());
    // An older callback table (shorter than this one's) is not used either.
    args.struct_size = sizeof args;
    callbacks.struct_size = offsetof(ilp_host_callbacks, log);
    CHECK_FALSE(ilp::plugin::Host(args).cancelled());
    ilp::plugin::Host().log(ILP_LOG_INFO, "no host: dropped");
}
