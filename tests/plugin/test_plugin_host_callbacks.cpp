// The host callback table of the plugin ABI (ilp_host_callbacks: cancellation check and log):
// a cancel request stops one long estimate() call of each in-tree plugin from inside, a plugin's
// log lines reach Progress::log, and a plugin cannot pass off a failure as a cancellation.
#include <doctest/doctest.h>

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

namespace {

// Forwards to a plugin estimator and, when a call ends in ilp::Cancelled, counts the output
// entries the plugin wrote (the adapter fills the output with NaN before the call).
class WatchingEstimator : public ilp::RadianceEstimator {
public:
    explicit WatchingEstimator(std::unique_ptr<ilp::RadianceEstimator> inner) : inner_(std::move(inner)) {}
    const ilp::EstimatorInfo& info() const override { return inner_->info(); }
    void set_scene(const ilp::Scene& scene) override { inner_->set_scene(scene); }
    void set_sensors(const std::vector<ilp::SensorPoint>& sensors) override { inner_->set_sensors(sensors); }
    size_t sensor_count() const override { return inner_->sensor_count(); }
    void set_progress(const ilp::Progress* progress) override {
        progress_calls.push_back(progress);
        inner_->set_progress(progress);
    }
    void estimate(const ilp::Vec3* lights, size_t light_count, size_t sensor_begin, size_t sensor_end,
                  float* irradiance, float* std_error) override {
        ++calls;
        try {
            inner_->estimate(lights, light_count, sensor_begin, sensor_end, irradiance, std_error);
        } catch (const ilp::Cancelled&) {
            const size_t n = light_count * (sensor_end - sensor_begin) * 3;
            written_when_cancelled = 0;
            for (size_t k = 0; k < n; ++k) written_when_cancelled += !std::isnan(irradiance[k]);
            throw;
        }
    }

    std::vector<const ilp::Progress*> progress_calls;
    size_t calls = 0;
    size_t written_when_cancelled = size_t(-1);

private:
    std::unique_ptr<ilp::RadianceEstimator> inner_;
};

}  // namespace

TEST_CASE("host callbacks: cancelling the matrix stops the one long direct call inside it, and takes the progress back") {
    Fixture f;
    REQUIRE(f.usable("direct"));
    // One tile (the whole matrix in one estimate() call, 400,000 light-sensor pairs over the
    // plugin's thread pool), which compute_contributions cannot interrupt between tiles.
    const size_t nl = 200, ns = 2000;
    WatchingEstimator est(f.make("direct", {}, ns));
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

    // The request comes from the progress callback at fraction 0, after the last poll before the
    // tile: only the plugin, inside its one estimate() call, can see it in time. Without that, the
    // tile would run to its end (every entry written) and the poll after it would throw.
    ilp::CancelToken token;
    ilp::Progress progress;
    progress.cancel = &token;
    progress.callback = [&](const std::string&, double fraction) {
        if (fraction == 0.0) token.cancel();
        return true;
    };
    bool cancelled = false;
    try {
        (void)ilp::compute_contributions(est, candidates, sensors, options, progress);
    } catch (const ilp::Cancelled&) {
        cancelled = true;
    }
    CHECK(cancelled);
    CHECK(est.calls == 1);
    CHECK(est.written_when_cancelled == 0);
    // compute_contributions gave the estimator its progress for the matrix and took it back.
    REQUIRE(est.progress_calls.size() == 2);
    CHECK(est.progress_calls[0] == &progress);
    CHECK(est.progress_calls[1] == nullptr);

    // The token, still set, no longer stops calls; the matrix is whole and lit.
    const ilp::ContributionMatrix m = ilp::compute_contributions(est, candidates, sensors, options, {});
    double lit = 0;
    for (size_t j = 0; j < nl; ++j)
        for (size_t k = 0; k < 3 * ns; ++k) lit += m.column(j)[k];
    CHECK(lit > 0);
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
