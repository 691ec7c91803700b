// The coverage solver on real scenes through the real pipeline (direct estimator): error, light
// count and time per stage, at the paper's scale (~500 sensors, ~10,000 candidates) and at 10x
// (~5,000 sensors, >= 20,000 candidates). Also the cost of one complement query, and for
// ground-truth goals how far the recovered lights lie from the true ones.
// Usage: bench_solver [--quick] [--only NAME]   (--quick: paper scale only)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <string>
#include <vector>

#include "ilp/candidates.hpp"
#include "ilp/contribution.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/goal.hpp"
#include "ilp/ground_truth.hpp"
#include "ilp/scene.hpp"
#include "ilp/solver.hpp"
#include "solver/complement_search.hpp"
#include "solver/least_squares_system.hpp"
#include "solver/light_configuration.hpp"
#include "random/random.hpp"

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Case {
    std::string label, scene, goal;  // goal: a path, or JSON text when it starts with '{'
    int sensors;
    size_t cells;
};

void run(const Case& c, const ilp::PluginRegistry& registry) {
    try {
        auto t0 = std::chrono::steady_clock::now();
        ilp::Scene scene = ilp::Scene::load(c.scene);
        ilp::Goal goal = c.goal[0] == '{' ? ilp::Goal::parse(c.goal, c.label) : ilp::Goal::load(c.goal);
        goal.sensor_count = c.sensors;
        auto est = registry.create("direct");
        est->set_scene(scene);
        ilp::SensorSet sensors = ilp::sample_sensors(scene, goal);
        if (goal.kind == ilp::GoalKind::GroundTruth) ilp::apply_ground_truth(goal, *est, sensors);
        ilp::CandidateOptions co;
        co.target_count = c.cells;
        ilp::CandidateSet cand = ilp::CandidateSet::build(scene, sensors, co);
        double setup = seconds_since(t0);
        t0 = std::chrono::steady_clock::now();
        ilp::ContributionMatrix m = ilp::compute_contributions(*est, cand, sensors);
        double matrix = seconds_since(t0);

        // Complement queries as the tree and the annealing issue them (residuals of random
        // 8-light configurations): exact scan vs the 128-d prefilter with exact re-rank.
        double query_ms = 0, prefilter_ms = 0, build_s = 0, top1 = 0, overlap = 0, scored = 0, exited = 0;
        {
            ilp::solver::LeastSquaresSystem sys(m, sensors, 0);
            ilp::solver::ComplementSearch exact(sys);
            ilp::solver::ComplementSearchOptions po;
            po.prefilter_dims = 128;
            ilp::solver::ComplementSearch pre(sys, po);
            build_s = pre.build_seconds();
            ilp::random::Random rng(3);
            const int nq = 20;
            for (int q = 0; q < nq; ++q) {
                std::vector<uint32_t> set;
                for (int k = 0; k < 8; ++k) set.push_back(uint32_t(rng.below(cand.size())));
                std::sort(set.begin(), set.end());
                set.erase(std::unique(set.begin(), set.end()), set.end());
                auto cfg = ilp::solver::fit_configuration(sys, set);
                auto r = sys.residual(cfg.lights, cfg.a);
                auto a = exact.query(r, 12, set), b = pre.query(r, 12, set);
                top1 += a[0] == b[0];
                for (auto j : a) overlap += std::count(b.begin(), b.end(), j);
            }
            query_ms = 1e3 * exact.seconds() / nq;
            prefilter_ms = 1e3 * pre.seconds() / nq;
            top1 /= nq;
            scored = double(pre.prefilter_scored()) / double(std::max<size_t>(1, pre.prefilter_offered()));
            exited = double(pre.prefilter_exited()) / double(std::max<size_t>(1, pre.prefilter_offered()));
            overlap /= 12.0 * nq;
        }

        ilp::SolveOptions o;
        std::clock_t cpu0 = std::clock();
        ilp::LightDesign d = ilp::solve(sensors, cand, m, ilp::ColumnSource(*est, sensors), o);
        double cpu = double(std::clock() - cpu0) / CLOCKS_PER_SEC;
        double check = ilp::design_error(sensors, d.lights, ilp::ColumnSource(*est, sensors));
        std::printf("%-34s %6zu %7zu %5zu %4zu %7.2f %7.2f %7.2f | %6.2f %6.2f", c.label.c_str(), sensors.size(),
                    cand.size(), d.initial_light_count, d.lights.size(), d.error_before_refine, d.error, check, setup,
                    matrix);
        for (const auto& t : d.timings) std::printf(" %6.2f", t.seconds);
        std::printf(" %6.2f | query exact %.2f ms, prefilter %.2f ms (build %.2f s, %.0f%% of candidates scored, "
                    "%.0f%% stopped early), top-1 agree %.0f%%, top-12 overlap %.0f%%",
                    cpu, query_ms, prefilter_ms, build_s, 100 * scored, 100 * exited, 100 * top1, 100 * overlap);
        if (goal.kind == ilp::GoalKind::GroundTruth) {
            double worst = 0, sum = 0;
            for (const auto& g : goal.lights) {
                double best = 1e30;
                for (const auto& l : d.lights) best = std::min(best, double(ilp::length(l.position - g.position)));
                worst = std::max(worst, best);
                sum += best;
            }
            std::printf("  truth %zu lights: mean/max distance %.3f/%.3f m", goal.lights.size(),
                        sum / double(goal.lights.size()), worst);
        }
        std::printf("\n");
        std::fflush(stdout);
    } catch (const ilp::Error& e) {
        std::printf("%-34s skipped: %s\n", c.label.c_str(), e.what());
    }
}

}  // namespace

int main(int argc, char** argv) {
    bool quick = false;
    std::string only;
    for (int i = 1; i < argc; ++i) {
        if (!std::strcmp(argv[i], "--quick")) quick = true;
        if (!std::strcmp(argv[i], "--only") && i + 1 < argc) only = argv[++i];
    }
    const std::string src = ILP_SOURCE_DIR, shared = ILP_SHARED_SCENES;
    std::vector<Case> cases;
    for (int scale = 1; scale <= (quick ? 1 : 10); scale *= 10) {
        const int ns = 500 * scale;
        const size_t cells = scale == 1 ? 14000 : 40000;  // ~10,000 and ~28,000 candidates after filtering
        const std::string tag = scale == 1 ? " 1x" : " 10x";
        cases.push_back({"apartment ground truth" + tag, src + "/demo/apartment.obj",
                         src + "/demo/apartment-ground-truth.json", ns, cells});
        cases.push_back({"apartment uniform floor" + tag, src + "/demo/apartment.obj",
                         R"({"regions": [{"material": "floor", "facing": "up", "target": 300}], "unit": "lx"})", ns, cells});
        cases.push_back({"sponza uniform floor" + tag, shared + "/sponza-dabrovic/sponza.obj",
                         R"({"regions": [{"material": "sp_00_pod", "facing": "up", "target": 100}]})", ns, cells});
        cases.push_back({"breakfast-room floor" + tag, shared + "/breakfast-room/breakfast-room.obj",
                         R"({"regions": [{"facing": "up", "target": 100}]})", ns, cells});
        cases.push_back({"sibenik floor" + tag, shared + "/sibenik/sibenik.obj",
                         R"({"regions": [{"material": "pod", "facing": "up", "target": 100}]})", ns, cells});
    }
    ilp::PluginRegistry registry;
    std::printf("direct estimator, default SolveOptions (threads = all cores); errors in %%, times in s\n");
    std::printf("%-34s %6s %7s %5s %4s %7s %7s %7s | %6s %6s %6s %6s %6s %6s %6s %6s\n", "case", "N_s", "N_L",
                "|P0|", "k", "err cut", "err", "recheck", "setup", "matrix", "nnls", "tree", "cuts", "refine",
                "total", "cpu");
    for (const Case& c : cases)
        if (only.empty() || c.label.find(only) != std::string::npos) run(c, registry);
    return 0;
}
