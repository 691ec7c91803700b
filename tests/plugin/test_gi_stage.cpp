// The interreflection stage (ilp/gi_stage.hpp) with the real pathtrace plugin: in a closed box
// room with albedo 0.7 whose goal is the GI of two known lights, a design solved on direct
// light is far too bright once interreflection counts; the stage brings it back to the goal,
// and the error it reports is what the GI estimator measures for its lights.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "ilp/candidates.hpp"
#include "ilp/contribution.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/gi_stage.hpp"
#include "ilp/scene.hpp"
#include "ilp/solver.hpp"

namespace {

using ilp::Vec3;

ilp::Scene gi_box_room() {
    std::vector<Vec3> p;
    std::vector<ilp::Triangle> t;
    auto quad = [&](Vec3 a, Vec3 b, Vec3 c, Vec3 d) {
        const uint32_t k = static_cast<uint32_t>(p.size());
        p.insert(p.end(), {a, b, c, d});
        t.push_back({{k, k + 1, k + 2}, 0, 0});
        t.push_back({{k, k + 2, k + 3}, 0, 0});
    };
    const Vec3 lo(0, 0, 0), hi(6, 3, 4);
    quad({lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, lo.y, hi.z}, {lo.x, lo.y, hi.z});
    quad({lo.x, hi.y, lo.z}, {hi.x, hi.y, lo.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z});
    quad({lo.x, lo.y, lo.z}, {lo.x, hi.y, lo.z}, {lo.x, hi.y, hi.z}, {lo.x, lo.y, hi.z});
    quad({hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {hi.x, hi.y, hi.z}, {hi.x, lo.y, hi.z});
    quad({lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z}, {lo.x, hi.y, lo.z});
    quad({lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z}, {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z});
    return ilp::Scene::from_triangles(p, t, {{"walls", ilp::Rgb(0.7f, 0.7f, 0.7f)}}, {});
}

}  // namespace

TEST_CASE("gi stage: a direct-light design made to hold under interreflection in a closed box") {
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    const ilp::Scene scene = gi_box_room();
    auto direct = reg.create("direct", {{"threads", "2"}});
    // share=1: each sensor its own paths, as in the CLI's GI stage (light_paths turns sharing
    // off). With share=16 the stage's outcome is a matter of seed: over seeds 3-6 it stopped
    // after 2 rounds at 3.8-4.7 % in three (lights 0.37-0.54 m off), reached 0.68 % in one;
    // with share=1 all four reached 1.06-1.44 % with every light within 0.12 m.
    auto gi = reg.create("pathtrace", {{"samples", "512"}, {"seed", "3"}, {"threads", "2"}, {"share", "1"}});
    auto gi_cheap = reg.create("pathtrace", {{"samples", "32"}, {"seed", "3"}, {"threads", "2"}});
    auto truth = reg.create("pathtrace", {{"samples", "4096"}, {"seed", "11"}, {"threads", "2"}});
    for (auto* e : {direct.get(), gi.get(), gi_cheap.get(), truth.get()}) e->set_scene(scene);

    ilp::SensorSet sensors;
    for (int i = 0; i < 12; ++i)
        for (int j = 0; j < 8; ++j) {
            ilp::Sensor s;
            s.position = Vec3(0.25f + 0.5f * i, 1e-3f, 0.25f + 0.5f * j);
            s.normal = Vec3(0, 1, 0);
            sensors.push_back(s);
        }
    // The goal: two known lights, lit with interreflection (another seed, many paths).
    const std::vector<Vec3> known = {{1.6f, 2.4f, 2.1f}, {4.3f, 2.5f, 1.8f}};
    const std::vector<float> known_flux = {900.0f, 1300.0f};
    {
        truth->set_sensors(ilp::sensor_points(sensors));
        std::vector<float> e(3 * known.size() * sensors.size());
        truth->estimate(known.data(), known.size(), 0, sensors.size(), e.data(), nullptr);
        for (size_t i = 0; i < sensors.size(); ++i) {
            float v = 0;
            for (size_t l = 0; l < known.size(); ++l) v += known_flux[l] * e[3 * (l * sensors.size() + i)];
            sensors[i].target = ilp::Rgb(v, v, v);
        }
    }
    std::vector<Vec3> grid;
    for (float x = 0.35f; x < 6; x += 0.5f)
        for (float y = 1.6f; y < 2.9f; y += 0.4f)
            for (float z = 0.35f; z < 4; z += 0.5f) grid.emplace_back(x, y, z);
    ilp::Bounds box;
    box.extend(Vec3(0.2f, 1.5f, 0.2f));
    box.extend(Vec3(5.8f, 2.9f, 3.8f));
    const ilp::CandidateSet candidates = ilp::CandidateSet::from_positions(grid, box);
    const ilp::ContributionMatrix m = ilp::compute_contributions(*direct, candidates, sensors, {});
    ilp::SolveOptions so;
    so.exact_lights = 2;
    so.threads = 2;
    ilp::LightDesign d = ilp::solve(sensors, candidates, m, ilp::ColumnSource(*direct, sensors), so);
    REQUIRE(d.lights.size() == 2);

    ilp::GiStageOptions go;
    go.threads = 2;
    go.max_rounds = 10;
    go.refine_sweeps = 4;
    const ilp::GiStageReport r = ilp::interreflection_stage(sensors, candidates, m, ilp::ColumnSource(*direct, sensors), ilp::ColumnSource(*gi, sensors), go, d);
    // Searched on direct light only, the design is far too bright once walls reflect.
    CHECK(r.direct_design_gi_error > 30.0);
    CHECK(r.gi_direct_ratio > 1.4);
    CHECK(r.gi_direct_ratio < 4.5);
    // The stage brings it to the goal (the truth is two lights; the rest is path noise).
    CHECK(r.gi_error < 4.0);
    CHECK(r.gi_error < 0.15 * r.direct_design_gi_error);
    CHECK(d.error == doctest::Approx(r.gi_error));
    CHECK(r.round_errors.size() == r.rounds);
    // Refinement (direct light plus each light's measured indirect part) carried the lights down
    // to the true ones: each within 0.3 m of one.
    for (const Vec3& k : known) {
        float nearest = 1e9f;
        for (const ilp::Light& l : d.lights) nearest = std::min(nearest, ilp::length(l.position - k));
        CHECK(nearest < 0.3f);
    }
    CHECK(r.rounds >= 1);
    // The reported error is the GI estimator's for the final lights, recomputed independently;
    // and an independent evaluation (other seed, more paths) agrees within the noise.
    CHECK(ilp::design_error(sensors, d.lights, ilp::ColumnSource(*gi, sensors)) == doctest::Approx(d.error).epsilon(1e-3));
    CHECK(ilp::design_error(sensors, d.lights, ilp::ColumnSource(*truth, sensors)) < d.error + 2.0);
    double total = 0;
    for (const ilp::Light& l : d.lights) total += l.flux.r;
    CHECK(total == doctest::Approx(900.0 + 1300.0).epsilon(0.08));
    for (const ilp::Light& l : d.lights) CHECK(candidates.admissible(l.position));

    // Bad options are refused by name.
    ilp::GiStageOptions bad;
    bad.max_rounds = 0;
    ilp::LightDesign copy = d;
    CHECK_THROWS_AS(ilp::interreflection_stage(sensors, candidates, m, ilp::ColumnSource(*direct, sensors), ilp::ColumnSource(*gi, sensors), bad, copy), ilp::Error);
}

TEST_CASE("gi stage: the evaluation options are the CLI's defaults, each a pathtrace option") {
    // What `ilp solve` passes to its GI estimator (and records as gi_estimator_options).
    const ilp::EstimatorOptions defaults = ilp::gi_evaluation_options(ilp::GiEvaluationSettings{});
    const ilp::EstimatorOptions expected = {{"samples", "8192"}, {"bounces", "2"}, {"seed", "1"}, {"light_paths", "4096"},
                                            {"light_connections", "1"}};
    CHECK(defaults == expected);
    ilp::GiEvaluationSettings s;
    s.samples = 128;
    s.light_paths = 0;  // off: no key at all (pathtrace's default 0), nor light_connections
    s.seed = 7;
    s.threads = 3;
    const ilp::EstimatorOptions other = {{"samples", "128"}, {"bounces", "2"}, {"seed", "7"}, {"threads", "3"}};
    CHECK(ilp::gi_evaluation_options(s) == other);
    // pathtrace refuses an unknown key, so creating it with both proves every key is its own.
    ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    CHECK_NOTHROW(reg.create("pathtrace", defaults));
    CHECK_NOTHROW(reg.create("pathtrace", ilp::gi_evaluation_options(s)));
    ilp::EstimatorOptions typo = defaults;
    typo.emplace_back("light_path", "4096");
    CHECK_THROWS_AS(reg.create("pathtrace", typo), ilp::Error);
}
