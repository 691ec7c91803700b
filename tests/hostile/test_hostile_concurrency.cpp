// Faults in time and threads: cancellation from another thread stops compute_contributions and
// ilp::solve promptly (the latency is measured and printed; only "it stops, with Cancelled,
// before the end" is asserted, since a loaded 2-core CI machine makes any bound flaky); the same
// seed gives byte-identical result JSON for 1 and 2 threads; two solves running at once in one
// process give what each gives alone (no shared mutable state).
#include <doctest/doctest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "hostile/hostile_support.hpp"
#include "ilp/candidates.hpp"
#include "ilp/contribution.hpp"
#include "ilp/estimator.hpp"
#include "ilp/goal.hpp"
#include "ilp/output.hpp"
#include "ilp/scene.hpp"
#include "ilp/solver.hpp"
#include "unit/test_solver_fixture.hpp"

using namespace ilp::hostile;
using Clock = std::chrono::steady_clock;

namespace {

double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

// An estimator whose every call takes a fixed time: the latency it lets us measure is
// compute_contributions' own (how soon after a block it notices the token).
class SlowEstimator : public ilp::RadianceEstimator {
public:
    explicit SlowEstimator(int ms_per_call) : ms_(ms_per_call) { info_.name = "slow"; }
    const ilp::EstimatorInfo& info() const override { return info_; }
    void set_scene(const ilp::Scene&) override {}
    void set_sensors(const std::vector<ilp::SensorPoint>& s) override { n_ = s.size(); }
    size_t sensor_count() const override { return n_; }
    void estimate(const ilp::Vec3*, size_t lights, size_t b, size_t e, float* out, float* err) override {
        std::this_thread::sleep_for(std::chrono::milliseconds(ms_));
        std::fill(out, out + lights * (e - b) * 3, 0.5f);
        if (err) std::fill(err, err + lights * (e - b) * 3, 0.0f);
        calls.fetch_add(1);
    }
    std::atomic<int> calls{0};

private:
    int ms_;
    size_t n_ = 0;
    ilp::EstimatorInfo info_;
};

// Cancels `token` from another thread `delay_ms` after `started` becomes true; records when.
struct DelayedCancel {
    ilp::CancelToken token;
    std::atomic<bool> started{false};
    Clock::time_point cancelled_at{};
    std::thread thread;
    explicit DelayedCancel(int delay_ms) {
        thread = std::thread([this, delay_ms] {
            while (!started.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
            std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
            cancelled_at = Clock::now();
            token.cancel();
        });
    }
    ~DelayedCancel() {
        started = true;
        if (thread.joinable()) thread.join();
    }
};

std::string canonical_json(ilp::LightDesign d) {
    // Timings are wall-clock; everything else must match to the byte.
    for (auto& t : d.timings) t.seconds = 0;
    return ilp::design_to_json(d);
}

}  // namespace

TEST_CASE("hostile: compute_contributions stops within a block of a cancel from another thread") {
    SlowEstimator est(20);
    ilp::SensorSet sensors = ilp::test::floor_sensors(10, 10);
    std::vector<ilp::Vec3> pos(2000, ilp::Vec3(0, 2, 3));
    ilp::CandidateSet cands = ilp::CandidateSet::from_positions(pos, ilp::test::room_bounds());
    ilp::ContributionOptions o;
    o.block_lights = 16;  // 125 calls of 20 ms: 2.5 s uncancelled
    DelayedCancel cancel(200);
    ilp::Progress p;
    p.cancel = &cancel.token;
    p.callback = [&](const std::string&, double) {
        cancel.started = true;
        return true;
    };
    bool cancelled = false;
    double latency = -1;
    try {
        ilp::compute_contributions(est, cands, sensors, o, p);
    } catch (const ilp::Cancelled&) {
        cancelled = true;
        latency = ms_since(cancel.cancelled_at);
    }
    cancel.thread.join();
    CHECK(cancelled);
    CHECK(est.calls.load() < 125);
    MESSAGE("compute_contributions cancel latency: " << latency << " ms (one block = 20 ms), after "
                                                     << est.calls.load() << " of 125 calls");
}

TEST_CASE("hostile: ilp::solve stops on a cancel from another thread, in any stage") {
    // 12,000 candidates x 240 sensors. The other thread cancels as soon as the stage in turn first
    // reports progress, so the request lands inside that stage whatever the machine's speed (fixed
    // delays did not: at 300 ms it could land in the last milliseconds of a 305 ms solve, after
    // its last check, and the solve rightly finished).
    ilp::test::TwoRoomEstimator est;
    ilp::SensorSet sensors = ilp::test::floor_sensors(20, 12);
    const std::vector<ilp::Vec3> truth = {{-3, 2.5f, 1}, {-1, 2.5f, 4}, {2, 2.5f, 2}, {3, 2.5f, 5}};
    ilp::test::apply_lights(est, sensors, truth, std::vector<ilp::Rgb>(truth.size(), ilp::Rgb(1000.0f)));
    std::vector<ilp::Vec3> grid = ilp::test::grid_candidates(0.2f);
    ilp::ContributionMatrix m = ilp::test::contributions_of(est, grid, sensors);
    ilp::CandidateSet cands = ilp::CandidateSet::from_positions(grid, ilp::test::room_bounds());

    for (const std::string target : {"nnls", "tree", "cut search", "refine"}) {
        CAPTURE(target);
        DelayedCancel cancel(0);
        std::string last_stage;
        ilp::Progress p;
        p.cancel = &cancel.token;
        p.callback = [&](const std::string& stage, double) {
            if (stage == target) cancel.started = true;
            last_stage = stage;
            return true;
        };
        ilp::SolveOptions o;
        o.threads = 2;
        const auto t0 = Clock::now();
        bool cancelled = false;
        double latency = -1;
        try {
            ilp::solve(sensors, cands, m, ilp::ColumnSource(est, sensors), o, p);
        } catch (const ilp::Cancelled&) {
            cancelled = true;
            latency = ms_since(cancel.cancelled_at);
        }
        cancel.started = true;  // releases the other thread should the stage never have come
        cancel.thread.join();
        const double total = ms_since(t0);
        CHECK(cancelled);
        MESSAGE("ilp::solve cancelled at the start of '" << target << "': latency " << latency << " ms, in stage '"
                                                          << last_stage << "', " << total << " ms in all");
    }
}

TEST_CASE("hostile: the same seed gives byte-identical results for 1 and 2 threads, solo and side by side") {
    const std::string dir = std::string(ILP_SOURCE_DIR) + "/demo/";
    const ilp::Scene scene = ilp::Scene::load(dir + "apartment.obj");
    ilp::Goal goal = ilp::Goal::load(dir + "apartment-goal.json");
    goal.sensor_count = 150;
    const ilp::SensorSet sensors = ilp::sample_sensors(scene, goal);
    REQUIRE(sensors.size() == 150);
    ilp::CandidateOptions co;
    co.target_count = 3000;
    const ilp::CandidateSet cands = ilp::CandidateSet::build(scene, sensors, co);
    MESSAGE("demo apartment: " << sensors.size() << " sensors, " << cands.size() << " candidates");
    CHECK(cands.size() > 1000);
    CHECK(cands.size() < 3000);

    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    auto make = [&](unsigned threads) {
        auto e = reg.create("direct", {{"threads", std::to_string(threads)}});
        e->set_scene(scene);
        return e;
    };
    ilp::SolveOptions o;
    o.seed = 5;
    o.refine_sweeps = 1;
    o.annealing_iterations = 200;
    o.annealing_patience = 50;
    auto run = [&](unsigned threads) {
        auto est = make(threads);
        const ilp::ContributionMatrix m = ilp::compute_contributions(*est, cands, sensors);
        ilp::SolveOptions so = o;
        so.threads = threads;
        return canonical_json(ilp::solve(sensors, cands, m, ilp::ColumnSource(*est, sensors), so));
    };
    const auto t0 = Clock::now();
    const std::string one = run(1);
    const double one_ms = ms_since(t0);
    CHECK(has(one, "\"lights\""));

    // Then two solves at once, each with its own estimator and matrix: one on 1 thread, one on
    // 2. Both must equal the solo 1-thread run, byte for byte: the thread count changes
    // nothing, and neither solve sees the other's state. (A solo 2-thread run would make a
    // failure easier to attribute but costs another solve in the normal suite.)
    std::string a, b, failure;
    auto guarded = [&](std::string& out, unsigned threads) {
        try {
            out = run(threads);
        } catch (const std::exception& e) {
            failure = e.what();
        }
    };
    std::thread ta(guarded, std::ref(a), 1u);
    std::thread tb(guarded, std::ref(b), 2u);
    ta.join();
    tb.join();
    CHECK(failure.empty());
    CHECK(a == one);
    CHECK(b == one);
    MESSAGE("one solve with 1 thread: " << one_ms << " ms");
}
