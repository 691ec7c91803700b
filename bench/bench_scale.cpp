// bench_scale: how the methods grow with the problem. The uniform-floor goal of one large shared
// scene (bench/goals/<scene>-uniform.json; default sponza-dabrovic) at N_s = 500, 2,000, 5,000
// sensors x N_L = 5,000, 20,000, 50,000 candidates (after filtering, to within ~30 %; the exact
// count is printed): time per stage and peak memory of the matrix and of each method.
//
// Peak memory: before a stage, "5" is written to /proc/self/clear_refs, which resets the
// kernel's peak-RSS counter (VmHWM) to the current RSS; after it, VmHWM minus the RSS at the start
// is the stage's own peak (MiB). Where clear_refs cannot be written, the figure is the growth of
// getrusage's ru_maxrss instead (a lower bound: it never goes down) and is marked with '*'.
//
// usage: bench_scale [--scene NAME] [--methods coverage,hld-1%,hld,nnls-threshold,greedy]
//                    [--sensors 500,2000] [--cells 5000,20000]    (default methods: coverage,hld-1%)
#include <sys/resource.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>

#include "table_runner.hpp"

namespace {

long status_kib(const char* key) {
    std::ifstream f("/proc/self/status");
    const size_t n = std::strlen(key);
    for (std::string line; std::getline(f, line);)
        if (line.compare(0, n, key) == 0) return std::atol(line.c_str() + n + 1);
    return -1;
}

// Measures one stage's peak resident memory above its starting RSS.
class PeakMeter {
public:
    void start() {
        std::ofstream f("/proc/self/clear_refs");
        f << "5";
        f.flush();
        exact_ = bool(f);
        rss0_ = status_kib("VmRSS:");
        rusage u{};
        getrusage(RUSAGE_SELF, &u);
        maxrss0_ = u.ru_maxrss;
    }
    std::string stop() const {
        double mib;
        if (exact_) {
            mib = double(status_kib("VmHWM:") - rss0_) / 1024.0;
        } else {
            rusage u{};
            getrusage(RUSAGE_SELF, &u);
            mib = double(u.ru_maxrss - maxrss0_) / 1024.0;
        }
        return ilp::bench::fixed(std::max(0.0, mib), 0) + (exact_ ? "" : "*");
    }

private:
    bool exact_ = false;
    long rss0_ = 0, maxrss0_ = 0;
};

std::vector<long> numbers(const std::string& text) {
    std::vector<long> out;
    std::stringstream s(text);
    for (std::string item; std::getline(s, item, ',');) out.push_back(std::atol(item.c_str()));
    return out;
}

}  // namespace

int main(int argc, char** argv) {
    std::string scene_key = "sponza-dabrovic";
    std::vector<std::string> methods = {"coverage", "hld-1%"};
    std::vector<long> sensor_counts = {500, 2000, 5000}, cell_counts = {5000, 20000, 50000};
    for (int i = 1; i + 1 < argc; i += 2) {
        const std::string a = argv[i], v = argv[i + 1];
        if (a == "--scene") scene_key = v;
        else if (a == "--sensors") sensor_counts = numbers(v);
        else if (a == "--cells") cell_counts = numbers(v);
        else if (a == "--methods") {
            methods.clear();
            std::stringstream s(v);
            for (std::string m; std::getline(s, m, ',');) methods.push_back(m);
        } else {
            std::cerr << "usage: bench_scale [--scene NAME] [--methods a,b] [--sensors n,n] [--cells n,n]\n";
            return 2;
        }
    }
    const std::string src = ILP_SOURCE_DIR;
    const std::string scene_path = ilp::bench::scene_path_for(scene_key, src, ILP_SHARED_SCENES);
    const std::string goal_path = src + "/bench/goals/" + scene_key + "-uniform.json";
    if (scene_path.empty()) {
        std::printf("bench_scale: scene '%s' not found in %s: nothing to measure\n", scene_key.c_str(), ILP_SHARED_SCENES);
        return 0;
    }
    ilp::PluginRegistry registry;
    std::printf("# bench_scale: %s, goal %s, direct estimator, solver threads = all cores\n", scene_key.c_str(),
                goal_path.c_str());
    std::printf("# memory: MiB above the stage's starting RSS (VmHWM after clear_refs; '*' = ru_maxrss growth)\n");
    std::printf("| N_s | N_L wanted | N_L | matrix s | matrix MiB | method | error %% | lights | time s | cpu s | MiB | stages (s) |\n");
    std::printf("|---:|---:|---:|---:|---:|---|---:|---:|---:|---:|---:|---|\n");
    std::fflush(stdout);
    for (long ns : sensor_counts)
        for (long nl : cell_counts) {
            try {
                ilp::Scene scene = ilp::Scene::load(scene_path);
                ilp::Goal goal = ilp::Goal::load(goal_path);
                goal.sensor_count = int(ns);
                auto est = registry.create("direct");
                est->set_scene(scene);
                ilp::SensorSet sensors = ilp::sample_sensors(scene, goal);
                ilp::CandidateSet cand = ilp::bench::build_candidates(scene, sensors, size_t(nl));
                PeakMeter meter;
                meter.start();
                auto t0 = std::chrono::steady_clock::now();
                ilp::ContributionMatrix m = ilp::compute_contributions(*est, cand, sensors);
                const double matrix_s = ilp::bench::seconds_since(t0);
                const std::string matrix_mib = meter.stop();
                for (const std::string& method : methods) {
                    meter.start();
                    ilp::SolveOptions o;
                    o.method = method;
                    std::string cells;
                    try {
                        const double cpu0 = ilp::bench::cpu_seconds_now();
                        ilp::LightDesign d;
                        if (method == "coverage") {
                            d = ilp::solve(sensors, cand, m, ilp::ColumnSource(*est, sensors), o);
                        } else if (method == "hld-1%") {  // the paper's other weak-light threshold
                            o.method = "hld";
                            ilp::solver::baselines::HldOptions h;
                            h.weak_threshold = 0.01;
                            d = ilp::solver::baselines::solve_hld(sensors, cand, m, ilp::ColumnSource(*est, sensors), o, {}, h);
                        } else {
                            d = ilp::solver::solve_baseline(sensors, cand, m, ilp::ColumnSource(*est, sensors), o);
                        }
                        double total = 0;
                        for (const auto& t : d.timings)
                            if (t.stage == "total") total = t.seconds;
                        cells = ilp::bench::fixed(d.error, 2) + " | " + std::to_string(d.lights.size()) + " | " +
                                ilp::bench::fixed(total, 2) + " | " +
                                ilp::bench::fixed(ilp::bench::cpu_seconds_now() - cpu0, 2) + " | " + meter.stop() + " | " +
                                ilp::bench::stage_summary(d.timings);
                    } catch (const ilp::Error& e) {
                        cells = std::string("failed: ") + e.what() + " | | | | |";
                    }
                    std::printf("| %ld | %ld | %zu | %.1f | %s | %s | %s |\n", long(sensors.size()), nl, cand.size(),
                                matrix_s, matrix_mib.c_str(), method.c_str(), cells.c_str());
                    std::fflush(stdout);
                }
            } catch (const ilp::Error& e) {
                std::printf("| %ld | %ld | | | | skipped: %s | | | | | | |\n", ns, nl, e.what());
            }
        }
    return 0;
}
