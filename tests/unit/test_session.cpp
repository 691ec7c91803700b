// ilp::Session: a re-solve after a one-region target edit reuses the contribution matrix (no
// estimator call computes it again), starts from the previous design and ends about as good as
// a cold solve of the edited goal; a moved sensor set recomputes the matrix; the saved state
// loads back (the next solve reuses it) and a corrupt or foreign cache is refused by name.
// The demo apartment through the direct estimator at 150 sensors and ~2,000 candidates.
#include <doctest/doctest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include "ilp/column_source.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/goal.hpp"
#include "ilp/plugin.hpp"
#include "ilp/scene.hpp"
#include "ilp/session.hpp"
#include "ilp/solver.hpp"

using namespace ilp;

namespace {

// Counts the lights the estimator evaluates (the matrix is 2,000 of them, 256 per call).
class SessionCountingEstimator : public RadianceEstimator {
public:
    explicit SessionCountingEstimator(RadianceEstimator& inner) : inner_(inner) {}
    const EstimatorInfo& info() const override { return inner_.info(); }
    void set_scene(const Scene& scene) override { inner_.set_scene(scene); }
    void set_sensors(const std::vector<SensorPoint>& s) override { inner_.set_sensors(s); }
    size_t sensor_count() const override { return inner_.sensor_count(); }
    void estimate(const Vec3* lights, size_t count, size_t b, size_t e, float* out, float* se) override {
        lights_evaluated += count;
        if (count >= 64) ++block_calls;  // the matrix's calls (256 lights each); refinement: a few
        inner_.estimate(lights, count, b, e, out, se);
    }
    size_t lights_evaluated = 0;
    size_t block_calls = 0;

private:
    RadianceEstimator& inner_;
};

struct Flat {
    std::shared_ptr<const Scene> scene;
    PluginRegistry registry{{ILP_PLUGIN_DIR}, false, false};
    std::unique_ptr<RadianceEstimator> direct;
    std::unique_ptr<SessionCountingEstimator> counted;
    Goal goal;
    SessionOptions options;
    // The quality tests' size by default; the save/load test, which runs instrumented (see
    // scripts/test_split.sh), a smaller one.
    explicit Flat(size_t sensors = 150, size_t candidates = 2000) {
        const std::string src = ILP_SOURCE_DIR;
        scene = std::make_shared<const Scene>(Scene::load(src + "/demo/apartment.obj"));
        goal = Goal::load(src + "/demo/apartment-goal.json");
        goal.sensor_count = sensors;
        direct = registry.create("direct");
        direct->set_scene(*scene);
        counted = std::make_unique<SessionCountingEstimator>(*direct);
        options.candidates = apply_placement(CandidateOptions{}, goal.placement);
        options.candidates.target_count = candidates;
    }
};

size_t region_index(const Goal& g, const std::string& name) {
    for (size_t r = 0; r < g.regions.size(); ++r)
        if (g.regions[r].name == name) return r;
    FAIL("no region " << name);
    return 0;
}

SolveOptions solve_options() {
    SolveOptions o;
    o.threads = 2;
    return o;
}

// The save/load test's solves: a prescribed count and a short annealing, since what it checks is
// the state that comes back, not the design's quality (the two tests above check that).
SolveOptions quick_solve_options() {
    SolveOptions o = solve_options();
    o.exact_lights = 8;
    o.annealing_iterations = 100;
    return o;
}

}  // namespace

TEST_CASE("session: a one-region edit re-solved warm reuses the matrix and matches a cold solve") {
    Flat f;
    Session session(f.scene, *f.counted, f.options);
    const LightDesign first = session.solve(f.goal, solve_options());
    CHECK(session.matrix_computations() == 1);
    CHECK_FALSE(session.last_report().matrix_reused);
    CHECK_FALSE(session.last_report().warm_started);
    const size_t candidates = session.candidates().size();
    CHECK(candidates > 1000);
    CHECK(f.counted->lights_evaluated >= candidates);
    CHECK(f.counted->block_calls >= candidates / 256);
    CHECK(first.error < 2.0 * first.bound_error + 1.0);

    struct Edit {
        const char* region;
        Rgb target;
    };
    const Edit edits[] = {{"living floor", Rgb(400, 400, 400)}, {"kitchen floor", Rgb(250, 250, 250)},
                          {"study floor", Rgb(0, 0, 0)}};
    Goal goal = f.goal;
    size_t kept = 0;
    for (const Edit& e : edits) {
        const std::string region = e.region;
        CAPTURE(region);
        goal.regions[region_index(goal, e.region)].target = e.target;
        const size_t before = f.counted->block_calls;
        const LightDesign warm = session.solve(goal, solve_options());
        const SessionReport& r = session.last_report();
        CHECK(r.matrix_reused);
        CHECK(session.matrix_computations() == 1);
        CHECK(r.warm_started);
        // No matrix again: no block of candidates was evaluated, only the refinement's lights.
        CHECK(f.counted->block_calls == before);
        // The design is judged on the edited targets: recompute its error independently.
        const double recheck = design_error(session.sensors().sensors, warm.lights,
                                            ColumnSource(*f.direct, session.sensors().sensors));
        CHECK(recheck == doctest::Approx(warm.error).epsilon(0.02));

        // A cold solve of the same edited goal in a fresh session.
        Session cold_session(f.scene, *f.direct, f.options);
        const LightDesign cold = cold_session.solve(goal, solve_options());
        MESSAGE(region << ": warm " << warm.error << " % (" << warm.lights.size() << " lights, "
                         << std::string(r.warm_kept ? "kept" : "cold fallback") << "), cold " << cold.error << " % ("
                         << cold.lights.size() << " lights), bound " << cold.bound_error << " %");
        CHECK(warm.bound_error == doctest::Approx(cold.bound_error).epsilon(1e-3));
        // Same quality: within 10 % (relative) or half a percentage point of the cold error.
        CHECK(warm.error <= std::max(1.1 * cold.error, cold.error + 0.5));
        kept += r.warm_kept;
        if (r.warm_kept) CHECK(warm.cuts.empty());  // no cut search ran
    }
    CHECK(kept >= 1);  // the warm path itself, not only its fallback
    // The switched-off study gets (almost) no light: its target is 0, and the design no longer
    // pays for a light there.
    CHECK(session.last_design().error < 100.0);
}

TEST_CASE("session: moved sensors recompute the matrix, warm start off runs the cold search") {
    Flat f;
    Session session(f.scene, *f.counted, f.options);
    (void)session.solve(f.goal, solve_options());
    const std::string layout = session.layout();
    Goal moved = f.goal;
    moved.seed = 7;  // other sensor positions
    (void)session.solve(moved, solve_options());
    CHECK(session.matrix_computations() == 2);
    CHECK_FALSE(session.last_report().matrix_reused);
    CHECK_FALSE(session.last_report().warm_started);
    CHECK(session.layout() != layout);

    SessionOptions off = f.options;
    off.warm_start = false;
    Session cold(f.scene, *f.direct, off);
    (void)cold.solve(f.goal, solve_options());
    Goal edited = f.goal;
    edited.regions[0].target = Rgb(400, 400, 400);
    const LightDesign d = cold.solve(edited, solve_options());
    CHECK(cold.last_report().matrix_reused);
    CHECK_FALSE(cold.last_report().warm_started);
    CHECK_FALSE(d.cuts.empty());  // the cut search ran
}

TEST_CASE("session: save and load keep the matrix, a corrupt or foreign cache is refused by name") {
    namespace fs = std::filesystem;
    const fs::path dir = fs::temp_directory_path() / ("ilp-session-test-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    const std::vector<std::pair<std::string, std::string>> fp = {{"scene", "apartment"}, {"estimator", "direct"}};
    Flat f(80, 600);
    LightDesign first;
    {
        Session session(f.scene, *f.direct, f.options);
        first = session.solve(f.goal, quick_solve_options());
        session.save(dir.string(), fp);
    }
    CHECK(fs::exists(dir / "manifest.json"));
    CHECK(fs::exists(dir / "contributions.bin"));
    CHECK(fs::exists(dir / "design.json"));
    {
        Session again(f.scene, *f.counted, f.options);
        std::string why;
        REQUIRE(again.load(dir.string(), fp, &why));
        Goal edited = f.goal;
        edited.regions[1].target = Rgb(250, 250, 250);
        const size_t before = f.counted->block_calls;
        const LightDesign d = again.solve(edited, quick_solve_options());
        CHECK(again.last_report().matrix_reused);
        CHECK(again.last_report().warm_started);
        CHECK(again.matrix_computations() == 0);
        CHECK(f.counted->block_calls == before);
        CHECK(d.error < 100.0);
        again.save(dir.string(), fp);  // the matrix is linked, not written again; still loads
        Session third(f.scene, *f.direct, f.options);
        CHECK(third.load(dir.string(), fp, &why));
    }
    {
        // Another fingerprint: not loaded, and `why` names what changed.
        Session other(f.scene, *f.direct, f.options);
        std::string why;
        CHECK_FALSE(other.load(dir.string(), {{"scene", "another"}, {"estimator", "direct"}}, &why));
        CHECK(why.find("scene changed") != std::string::npos);
    }
    {
        // A truncated matrix: an ilp::Error naming the file.
        const fs::path bin = dir / "contributions.bin";
        fs::resize_file(bin, fs::file_size(bin) - 4);
        Session broken(f.scene, *f.direct, f.options);
        try {
            (void)broken.load(dir.string(), fp);
            FAIL("a truncated matrix loaded");
        } catch (const Error& e) {
            CHECK(std::string(e.what()).find("contributions.bin") != std::string::npos);
            CHECK(std::string(e.what()).find("truncated") != std::string::npos);
        }
        // A flipped byte in the payload: the checksum says so.
        fs::resize_file(bin, fs::file_size(bin) + 4);
        {
            std::fstream io(bin, std::ios::in | std::ios::out | std::ios::binary);
            io.seekp(1000);
            io.put('\x7f');
        }
        try {
            (void)broken.load(dir.string(), fp);
            FAIL("a corrupt matrix loaded");
        } catch (const Error& e) {
            CHECK(std::string(e.what()).find("checksum") != std::string::npos);
        }
    }
    fs::remove_all(dir);
}
