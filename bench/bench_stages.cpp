// bench_stages: one coverage solve of one goal, with wall and process-CPU seconds per solver stage
// (stage boundaries taken from the progress callback, so the continuous search after refinement
// is timed on its own), error, light count and the traversal's counts. The contribution matrix can
// be cached on disk (--cache DIR), so that old and new solver builds are compared on the same
// matrix without paying for it twice.
//
// usage: bench_stages --scene NAME --goal NAME [--sensors N] [--cells N] [--seed S] [--threads T]
//                     [--cache DIR] [--repeat R] [--tree N] [--goal-seed S]
//   --goal-seed  the goal's sensor-sampling seed (another sensor set of the same goal)
//   --nnls 1  run only the NNLS over all candidates and report its passes, support, error, KKT
//   --tree    also print the tree (and annealed) error of the first N cuts
//   --scene   a folder of ../shared/scenes, or "apartment"; the goal is bench/goals/<scene>-<goal>.json
//   --eps-improv E, --lights K  the solve's eps_improv and exact_lights (defaults: the library's)
//   --goal-file  a goal file (relative to the source tree, e.g. demo/apartment-goal.json) instead;
//             --goal then only names it in the output and the cache
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>

#include "solver/least_squares_system.hpp"
#include "solver/light_configuration.hpp"
#include "solver/nnls.hpp"
#include "table_runner.hpp"

namespace {

struct StageClock {
    std::mutex mutex;
    std::string current;
    double wall0 = 0, cpu0 = 0;
    std::vector<std::tuple<std::string, double, double>> done;  // name, wall, cpu

    static double wall_now() {
        return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
    }
    void mark(const std::string& stage) {
        std::lock_guard<std::mutex> lock(mutex);
        if (stage == current) return;
        const double w = wall_now(), c = ilp::bench::cpu_seconds_now();
        if (!current.empty()) {
            done.emplace_back(current, w - wall0, c - cpu0);
            std::fprintf(stderr, "#   stage %-12s %8.2f s wall %8.2f s cpu\n", current.c_str(), w - wall0, c - cpu0);
        }
        current = stage;
        wall0 = w;
        cpu0 = c;
    }
};

bool load_matrix(const std::string& path, ilp::ContributionMatrix& m, size_t nl, size_t ns) {
    std::ifstream f(path, std::ios::binary);
    if (!f) return false;
    uint64_t hdr[2] = {0, 0};
    f.read(reinterpret_cast<char*>(hdr), sizeof hdr);
    if (!f || hdr[0] != nl || hdr[1] != ns) return false;
    m = ilp::ContributionMatrix(nl, ns);
    for (size_t j = 0; j < nl; ++j) f.read(reinterpret_cast<char*>(m.column(j)), std::streamsize(3 * ns * sizeof(float)));
    return bool(f);
}

void save_matrix(const std::string& path, const ilp::ContributionMatrix& m) {
    std::ofstream f(path + ".tmp", std::ios::binary);
    uint64_t hdr[2] = {m.candidates(), m.sensors()};
    f.write(reinterpret_cast<const char*>(hdr), sizeof hdr);
    for (size_t j = 0; j < m.candidates(); ++j)
        f.write(reinterpret_cast<const char*>(m.column(j)), std::streamsize(m.column_size() * sizeof(float)));
    f.close();
    if (f) std::filesystem::rename(path + ".tmp", path);
}

}  // namespace

int main(int argc, char** argv) {
    std::string scene_key, goal_name, cache, goal_file;
    int sensors_wanted = 500;
    size_t cells = 20000, repeat = 1, tree_levels = 0;
    bool nnls_only = false;
    uint64_t seed = 1;
    long goal_seed = -1;
    double eps_improv = -1;
    size_t exact_lights = 0;
    unsigned threads = 0;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i], v = argv[i + 1];
        if (a == "--scene") scene_key = v;
        else if (a == "--goal") goal_name = v;
        else if (a == "--goal-file") goal_file = v;
        else if (a == "--eps-improv") eps_improv = std::atof(v.c_str());
        else if (a == "--lights") exact_lights = size_t(std::atol(v.c_str()));
        else if (a == "--sensors") sensors_wanted = std::atoi(v.c_str());
        else if (a == "--cells") cells = size_t(std::atol(v.c_str()));
        else if (a == "--seed") seed = uint64_t(std::atoll(v.c_str()));
        else if (a == "--threads") threads = unsigned(std::atoi(v.c_str()));
        else if (a == "--cache") cache = v;
        else if (a == "--repeat") repeat = size_t(std::atol(v.c_str()));
        else if (a == "--goal-seed") goal_seed = std::atol(v.c_str());
        else if (a == "--nnls") nnls_only = v == "1";
        else if (a == "--tree") tree_levels = size_t(std::atol(v.c_str()));
        else {
            std::cerr << "usage: bench_stages --scene NAME --goal NAME [--sensors N] [--cells N] [--seed S] "
                         "[--threads T] [--cache DIR] [--repeat R]\n";
            return 2;
        }
    }
    if (scene_key.empty() || goal_name.empty()) {
        std::cerr << "bench_stages: --scene and --goal are required\n";
        return 2;
    }
    const std::string src = ILP_SOURCE_DIR;
    const std::string scene_path = ilp::bench::scene_path_for(scene_key, src, ILP_SHARED_SCENES);
    const std::string goal_path =
        goal_file.empty() ? src + "/bench/goals/" + scene_key + "-" + goal_name + ".json" : src + "/" + goal_file;
    if (scene_path.empty()) {
        std::printf("bench_stages: scene '%s' not found\n", scene_key.c_str());
        return 0;
    }
    try {
        ilp::PluginRegistry registry;
        ilp::Scene scene = ilp::Scene::load(scene_path);
        ilp::Goal goal = ilp::Goal::load(goal_path);
        goal.sensor_count = sensors_wanted;
        if (goal_seed >= 0) goal.seed = uint64_t(goal_seed);
        auto est = registry.create("direct");
        est->set_scene(scene);
        ilp::SensorSet sensors = ilp::sample_sensors(scene, goal);
        if (goal.kind == ilp::GoalKind::GroundTruth) ilp::apply_ground_truth(goal, *est, sensors);
        ilp::CandidateSet cand = ilp::bench::build_candidates(scene, sensors, cells);
        ilp::ContributionMatrix m;
        const std::string file = cache.empty() ? "" :
            cache + "/" + scene_key + "-" + goal_name + "-s" + std::to_string(goal.seed) + "-" + std::to_string(sensors.size()) + "-" +
            std::to_string(cand.size()) + ".mat";
        bool loaded = !file.empty() && load_matrix(file, m, cand.size(), sensors.size());
        auto t0 = std::chrono::steady_clock::now();
        if (!loaded) {
            m = ilp::compute_contributions(*est, cand, sensors);
            if (!file.empty()) save_matrix(file, m);
        }
        std::printf("# %s %s: %zu sensors, %zu candidates, matrix %s %.1f s\n", scene_key.c_str(), goal_name.c_str(),
                    sensors.size(), cand.size(), loaded ? "loaded" : "computed", ilp::bench::seconds_since(t0));
        if (nnls_only) {
            // NNLS over all candidates alone: passes, support, error and the worst KKT violation.
            ilp::solver::LeastSquaresSystem sys(m, sensors, threads);
            const double c0 = ilp::bench::cpu_seconds_now();
            ilp::solver::NnlsReport rep;
            ilp::solver::SparseSolution x = ilp::solver::nnls_all(sys, {}, &rep);
            const double cpu = ilp::bench::cpu_seconds_now() - c0;
            std::vector<float> r = sys.residual(x.index, x.a);
            std::vector<float> wr(r.size()), grad;
            for (size_t e = 0; e < r.size(); ++e) wr[e] = sys.weights3()[e] * r[e];
            sys.project_all(wr.data(), grad);
            double worst = 0;
            for (size_t j = 0; j < sys.candidates(); ++j)
                for (int c = 0; c < 3; ++c) {
                    const double n = sys.norm(j)[c];
                    if (n > 0) worst = std::max(worst, double(grad[3 * j + c]) / (n * std::sqrt(sys.yy()[c])));
                }
            double e2 = 0, y2 = 0;
            for (size_t e = 0; e < r.size(); ++e) {
                e2 += double(sys.weights3()[e]) * r[e] * r[e];
                y2 += double(sys.weights3()[e]) * sys.target()[e] * sys.target()[e];
            }
            std::printf("nnls: %zu passes, converged %d, support %zu, error %.4f %%, worst KKT %.3g, grey %d, cpu %.2f s\n",
                        rep.iterations, int(rep.converged), x.index.size(), 100 * std::sqrt(e2 / y2), worst,
                        int(sys.grey()), cpu);
            std::printf("matrix: %zu of %zu 8-sensor blocks read per pass over the candidates (%.1f %%)\n",
                        sys.blocks_read(), sys.blocks_dense(),
                        100.0 * double(sys.blocks_read()) / double(std::max<size_t>(1, sys.blocks_dense())));
            std::printf("runs: %zu (%.1f per candidate)\n", sys.runs(), double(sys.runs()) / double(sys.candidates()));
            double amax = 0;
            for (auto& a : x.a) amax = std::max({amax, a[0], a[1], a[2]});
            ilp::solver::LightConfiguration kept;
            for (size_t k = 0; k < x.index.size(); ++k)
                if (std::max({x.a[k][0], x.a[k][1], x.a[k][2]}) > 1e-3 * amax) {
                    kept.lights.push_back(x.index[k]);
                    kept.a.push_back(x.a[k]);
                }
            ilp::solver::LightConfiguration fitted = ilp::solver::fit_configuration(sys, kept.lights, &kept);
            std::printf("      above 1e-3 max: %zu, refitted error %.4f %%; largest a (x |c|):", kept.lights.size(), fitted.error);
            std::vector<std::pair<double, size_t>> big;
            for (size_t k = 0; k < x.index.size(); ++k) big.emplace_back(x.a[k][0], k);
            std::sort(big.rbegin(), big.rend());
            for (size_t t = 0; t < 6 && t < big.size(); ++t)
                std::printf(" %zu:%.3g (%.3g)", size_t(x.index[big[t].second]), big[t].first,
                            big[t].first * sys.norm(x.index[big[t].second])[0]);
            std::printf("\n");
            return 0;
        }
        for (size_t r = 0; r < repeat; ++r) {
            StageClock clock;
            ilp::Progress progress;
            progress.callback = [&](const std::string& stage, double) {
                clock.mark(stage);
                return true;
            };
            ilp::SolveOptions o;
            o.seed = seed;
            o.threads = threads;
            if (eps_improv >= 0) o.eps_improv = eps_improv;
            o.exact_lights = exact_lights;
            const double c0 = ilp::bench::cpu_seconds_now();
            auto w0 = std::chrono::steady_clock::now();
            clock.mark("setup");
            ilp::LightDesign d = ilp::solve(sensors, cand, m, ilp::ColumnSource(*est, sensors), o, progress);
            clock.mark("");
            const double wall = ilp::bench::seconds_since(w0), cpu = ilp::bench::cpu_seconds_now() - c0;
            std::printf("error %.4f %% | lights %zu | initial %zu (%.4f %%) | before refine %.3f %% | wall %.2f s | cpu %.2f s\n",
                        d.error, d.lights.size(), d.initial_light_count, d.cuts.empty() ? -1.0 : d.cuts.back().tree_error,
                        d.error_before_refine, wall, cpu);
            std::printf("  stages (wall/cpu s):");
            for (auto& [name, w, c] : clock.done) std::printf(" %s %.2f/%.2f;", name.c_str(), w, c);
            // A digest of the design (positions and fluxes, bit for bit), so that two builds can be
            // checked to give the same design.
            uint64_t digest = 1469598103934665603ull;
            auto mix = [&](const void* p, size_t n) {
                for (size_t b = 0; b < n; ++b) digest = (digest ^ static_cast<const unsigned char*>(p)[b]) * 1099511628211ull;
            };
            for (const ilp::Light& l : d.lights) {
                mix(&l.position, sizeof l.position);
                mix(&l.flux, sizeof l.flux);
            }
            std::printf("\n  recheck %.4f %% | error %.17g | design digest %016llx\n", ilp::design_error(sensors, d.lights, ilp::ColumnSource(*est, sensors)),
                        d.error, static_cast<unsigned long long>(digest));
            if (tree_levels > 0) {
                std::printf("  tree / annealed error by light count:");
                for (size_t k = 0; k < d.cuts.size() && k < tree_levels; ++k) {
                    std::printf(" %zu: %.3f", d.cuts[k].light_count, d.cuts[k].tree_error);
                    if (d.cuts[k].annealed_error >= 0) std::printf("/%.3f", d.cuts[k].annealed_error);
                    std::printf(";");
                }
                std::printf("\n");
            }
            std::fflush(stdout);
        }
    } catch (const std::exception& e) {
        std::printf("bench_stages: %s\n", e.what());
        return 1;
    }
    return 0;
}
