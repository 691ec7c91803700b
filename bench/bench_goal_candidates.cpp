// Sensor sampling and candidate construction on the shared real scenes: how long each stage
// takes and what each filter leaves. One line per scene and goal; skips scenes that are absent.
// "build cpu" is process CPU time over all threads: on a shared, loaded machine wall time alone
// says little, and build cpu / build s is the parallel speed-up actually obtained.
#include <chrono>
#include <ctime>
#include <cstdio>
#include <random>
#include <string>

#include "random/random.hpp"
#include "ilp/candidates.hpp"
#include "ilp/error.hpp"
#include "ilp/goal.hpp"
#include "ilp/scene.hpp"

namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

struct Case {
    const char* file;
    const char* goal;  // sensors: 5000
    size_t cells;
};

}  // namespace

int main() {
    const std::string root = ILP_SHARED_SCENES;
    const Case cases[] = {
        {"sponza-dabrovic/sponza.obj",
         R"({"sensors": 5000, "regions": [{"material": "sp_00_pod", "facing": "up", "target": 100}]})", 20000},
        {"sponza-dabrovic/sponza.obj", R"({"type": "ground_truth", "sensors": 5000, "lights": [{"position": [0, 5, 0], "flux": 1}]})", 20000},
        {"breakfast-room/breakfast-room.obj",
         R"({"sensors": 5000, "regions": [{"facing": "up", "target": 100}]})", 20000},
        {"breakfast-room/breakfast-room.obj",
         R"({"type": "ground_truth", "sensors": 5000, "lights": [{"position": [0, 2, 0], "flux": 1}]})", 20000},
        {"sibenik/sibenik.obj", R"({"sensors": 5000, "regions": [{"material": "pod", "facing": "up", "target": 100}]})", 20000},
    };
    std::printf("%-36s %9s %8s %9s %9s %9s %9s  filters (remaining)\n", "scene / goal", "triangles",
                "load s", "sensors s", "build s", "build cpu", "adm. us");
    for (const Case& c : cases) {
        std::string path = root + "/" + c.file;
        try {
            auto t0 = std::chrono::steady_clock::now();
            ilp::Scene scene = ilp::Scene::load(path);
            double load = seconds_since(t0);
            ilp::Goal goal = ilp::Goal::parse(c.goal, "bench goal");
            t0 = std::chrono::steady_clock::now();
            ilp::SensorSet sensors = ilp::sample_sensors(scene, goal);
            double sample = seconds_since(t0);
            ilp::CandidateOptions o;
            o.target_count = c.cells;
            t0 = std::chrono::steady_clock::now();
            std::clock_t cpu0 = std::clock();
            ilp::CandidateSet cand = ilp::CandidateSet::build(scene, sensors, o);
            double build = seconds_since(t0);
            double build_cpu = double(std::clock() - cpu0) / CLOCKS_PER_SEC;
            // admissible() as the refinement calls it: points jittered around candidates
            ilp::random::Random rng(5);
            size_t n = 20000, ok = 0;
            t0 = std::chrono::steady_clock::now();
            for (size_t i = 0; i < n; ++i) {
                ilp::Vec3 p = cand.positions()[rng.below(cand.size())];
                for (int k = 0; k < 3; ++k) p[k] += (rng.uniform_float() - 0.5f) * cand.cell_size();
                ok += cand.admissible(p);
            }
            double adm = seconds_since(t0) / double(n) * 1e6;
            std::string label = std::string(c.file).substr(0, std::string(c.file).find('/')) +
                                (goal.kind == ilp::GoalKind::GroundTruth ? " (all, auto side)" : " (floor)");
            std::printf("%-36s %9zu %8.2f %9.3f %9.2f %9.2f %9.2f ", label.c_str(), scene.triangle_count(), load,
                        sample, build, build_cpu, adm);
            for (const auto& r : cand.report()) std::printf(" %s %zu;", r.filter.c_str(), r.remaining);
            std::printf("  cell %.3f, %.0f%% of jittered points admissible\n", double(cand.cell_size()),
                        100.0 * double(ok) / double(n));
        } catch (const ilp::Error& e) {
            std::printf("%-36s skipped: %s\n", c.file, e.what());
        }
    }
    return 0;
}
