// Interactive edits (ilp::Session): a cold solve of an edited goal (sensors, candidates,
// contribution matrix, the whole search) against the warm re-solve of a session that solved the
// unedited goal (matrix reused, started from its design), for one-region edits of the demo flat
// (demo/apartment.obj + demo/apartment-goal.json, the default grid of ~20,000 cells, the direct
// estimator as `ilp solve --gi off` runs it). Wall and CPU seconds (the process's, all threads),
// medians of --runs; the errors of both designs and the bound. Each warm run starts from the
// same state: a session loaded from the cache the unedited solve saved and re-solved on the
// unedited goal (neither timed), as an interactive host holds it before the edit.
//
//   bench_session [--runs 3] [--threads 0] [--sensors 500] [--candidates 20000] [--search 1]
// (--search 1 also times the cold search with the matrix kept: the "search" column, else 0).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <unistd.h>

#include "ilp/candidates.hpp"
#include "ilp/error.hpp"
#include "ilp/goal.hpp"
#include "ilp/plugin.hpp"
#include "ilp/scene.hpp"
#include "ilp/session.hpp"

using namespace ilp;

namespace {

double cpu_now() {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

struct Timing {
    double wall = 0, cpu = 0;
};

template <class F>
Timing timed(F&& f) {
    const auto w0 = std::chrono::steady_clock::now();
    const double c0 = cpu_now();
    f();
    Timing t;
    t.cpu = cpu_now() - c0;
    t.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count();
    return t;
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.empty() ? 0.0 : v[v.size() / 2];
}

struct Edit {
    const char* label;
    const char* region;
    Rgb target;
};

}  // namespace

int main(int argc, char** argv) {
    size_t runs = 3, sensors = 500, candidates = 20000;
    unsigned threads = 0;
    bool search = false;
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i];
        const unsigned long v = std::strtoul(argv[i + 1], nullptr, 10);
        if (a == "--runs") runs = std::max<size_t>(1, v);
        else if (a == "--threads") threads = unsigned(v);
        else if (a == "--sensors") sensors = v;
        else if (a == "--candidates") candidates = v;
        else if (a == "--search") search = v != 0;
        else {
            std::fprintf(stderr, "unknown option %s\n", a.c_str());
            return 2;
        }
    }
    try {
        const std::string src = ILP_SOURCE_DIR;
        auto scene = std::make_shared<const Scene>(Scene::load(src + "/demo/apartment.obj"));
        Goal base = Goal::load(src + "/demo/apartment-goal.json");
        base.sensor_count = int(sensors);
        PluginRegistry registry;
        auto direct = registry.create("direct");
        direct->set_scene(*scene);
        SessionOptions so;
        so.candidates = apply_placement(CandidateOptions{}, base.placement);
        so.candidates.target_count = candidates;
        SolveOptions o;
        o.threads = threads;

        const std::string dir =
            (std::filesystem::temp_directory_path() / ("ilp-bench-session-" + std::to_string(::getpid()))).string();
        std::filesystem::remove_all(dir);
        const std::vector<std::pair<std::string, std::string>> fp = {{"bench", "apartment"}};
        LightDesign first;
        const Timing t_first = timed([&] {
            Session s(scene, *direct, so);
            first = s.solve(base, o);
            s.save(dir, fp);
        });
        std::printf("demo flat, %zu sensors, %zu candidates asked, direct estimator, threads %u, medians of %zu\n",
                    sensors, candidates, threads, runs);
        std::printf("unedited goal, cold: %.2f s wall, %.2f s CPU (saving the cache included); %zu lights, error %.2f %%, "
                    "bound %.2f %%\n\n", t_first.wall, t_first.cpu, first.lights.size(), first.error, first.bound_error);
        const Edit edits[] = {{"living 300 -> 400 lx", "living floor", Rgb(400, 400, 400)},
                              {"kitchen 500 -> 250 lx", "kitchen floor", Rgb(250, 250, 250)},
                              {"study off (0 lx)", "study floor", Rgb(0, 0, 0)},
                              {"corridor 100 -> 200 lx", "corridor floor", Rgb(200, 200, 200)}};
        std::printf("%-24s %9s %8s %9s %8s %7s %7s %7s %7s %6s %6s  %s\n", "edit", "cold wall", "cold CPU", "warm wall",
                    "warm CPU", "cold %", "warm %", "bound %", "search", "cold k", "warm k", "warm kept");
        for (const Edit& e : edits) {
            Goal g = base;
            bool found = false;
            for (GoalRegion& r : g.regions)
                if (r.name == e.region) {
                    r.target = e.target;
                    found = true;
                }
            if (!found) throw Error(std::string("bench_session: no region ") + e.region);
            std::vector<double> cw, cc, ww, wc, sw;
            std::map<std::string, std::vector<double>> stages;
            LightDesign cold, warm;
            bool kept = true;
            for (size_t k = 0; k < runs; ++k) {
                const Timing c = timed([&] {
                    Session s(scene, *direct, so);
                    cold = s.solve(g, o);
                });
                cw.push_back(c.wall);
                cc.push_back(c.cpu);
                // The cold search alone (the matrix kept): what the warm start saves beyond the matrix.
                // The interactive case: a session holding the unedited goal's solve (loaded from
                // the cache and re-solved on the unedited goal, not timed), then the edit.
                Session s(scene, *direct, so);
                if (!s.load(dir, fp)) throw Error("bench_session: the cache did not load");
                (void)s.solve(base, o);
                SessionOptions off = so;
                const Timing w = timed([&] { warm = s.solve(g, o); });
                for (const StageTiming& t : warm.timings) stages[t.stage].push_back(t.seconds);
                kept = kept && s.last_report().warm_kept;
                ww.push_back(w.wall);
                wc.push_back(w.cpu);
                if (search) {
                    off.warm_start = false;
                    Session search_only(scene, *direct, off);
                    if (!search_only.load(dir, fp)) throw Error("bench_session: the cache did not load");
                    sw.push_back(timed([&] { (void)search_only.solve(g, o); }).wall);
                }
            }
            std::printf("%-24s %9.3f %8.3f %9.3f %8.3f %7.2f %7.2f %7.2f %7.3f %6zu %6zu  %s\n", e.label, median(cw),
                        median(cc), median(ww), median(wc), cold.error, warm.error, cold.bound_error, median(sw),
                        cold.lights.size(), warm.lights.size(), kept ? "yes" : "no (cold fallback)");
            std::printf("%-24s   warm stages (wall s):", "");
            for (const StageTiming& t : warm.timings) std::printf(" %s %.3f", t.stage.c_str(), median(stages[t.stage]));
            std::printf("\n");
            std::fflush(stdout);
        }
        std::printf("\ncold: a fresh session (sampling, candidates, matrix, search); warm: a session holding the "
                    "unedited goal's solve; search: with --search 1, the cold search with the matrix kept (wall s; 0 = not run)\n");
        std::filesystem::remove_all(dir);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_session: %s\n", e.what());
        return 1;
    }
    return 0;
}
