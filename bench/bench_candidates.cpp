// The "sees a sensor" candidate filter, before and after the blocker cache, side by side in one
// run on the six benchmark scenes (../shared/scenes with bench/goals/<scene>-uniform.json, and
// demo/apartment.obj with demo/apartment-goal.json; absent scenes are skipped with a message).
// For each scene: the free cells the filter decides (default options: 20,000 grid cells), the
// process CPU seconds (all threads) of the old walk — every facing sensor by Embree, 8-ray
// packets — and of the cached walk, their ratio, whether every cell got the same answer, and
// the CPU seconds of the whole CandidateSet::build as it now runs. Medians of --repeat runs.
//
// usage: bench_candidates [--sensors N] [--repeat R] [--only TEXT]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>
#include <vector>

#include "candidates/sensor_visibility.hpp"
#include "parallel/parallel_for.hpp"
#include "geometry/ray_scene.hpp"
#include "ilp/candidates.hpp"
#include "ilp/error.hpp"
#include "ilp/goal.hpp"
#include "ilp/scene.hpp"

namespace {

double cpu_seconds() { return double(std::clock()) / CLOCKS_PER_SEC; }

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

struct Problem {
    std::string name, scene, goal;
};

}  // namespace

int main(int argc, char** argv) {
    int sensors_override = 0, repeat = 3;
    std::string only;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--sensors" && i + 1 < argc) {
            sensors_override = std::atoi(argv[++i]);
        } else if (a == "--repeat" && i + 1 < argc) {
            repeat = std::max(1, std::atoi(argv[++i]));
        } else if (a == "--only" && i + 1 < argc) {
            only = argv[++i];
        } else {
            std::fprintf(stderr, "usage: bench_candidates [--sensors N] [--repeat R] [--only TEXT]\n");
            return 2;
        }
    }
    namespace fs = std::filesystem;
    const std::string src = ILP_SOURCE_DIR, shared = ILP_SHARED_SCENES;
    std::vector<Problem> problems;
    for (const char* name : {"sibenik", "sponza-dabrovic", "breakfast-room", "cornell-box", "veach-ajar"}) {
        std::string obj;
        if (fs::is_directory(fs::path(shared) / name))
            for (const auto& e : fs::directory_iterator(fs::path(shared) / name))
                if (e.path().extension() == ".obj") obj = e.path().string();
        if (obj.empty()) {
            std::printf("%-16s skipped: no .obj in %s/%s (../shared/scenes absent?)\n", name, shared.c_str(), name);
            continue;
        }
        problems.push_back({name, obj, src + "/bench/goals/" + name + "-uniform.json"});
    }
    problems.push_back({"apartment", src + "/demo/apartment.obj", src + "/demo/apartment-goal.json"});

    std::printf("sees-a-sensor filter, process CPU s (%u threads), median of %d\n", ilp::parallel::resolve_threads(0), repeat);
    std::printf("%-16s %7s %7s %8s %10s %10s %7s %9s %10s\n", "scene", "sensors", "cells", "visible", "before s",
                "after s", "ratio", "same", "build s");
    for (const Problem& pr : problems) {
        if (!only.empty() && pr.name.find(only) == std::string::npos) continue;
        try {
            ilp::Scene scene = ilp::Scene::load(pr.scene);
            ilp::Goal goal = ilp::Goal::load(pr.goal);
            if (sensors_override > 0) goal.sensor_count = sensors_override;
            ilp::SensorSet sensors = ilp::sample_sensors(scene, goal);
            // The cells the filter decides: free space, near the goal or not (build() records
            // visibility for those too, for admissible()).
            ilp::CandidateOptions free_only;
            free_only.require_visible = false;
            free_only.min_distance_goal = 0;
            const std::vector<ilp::Vec3> cells = ilp::CandidateSet::build(scene, sensors, free_only).positions();
            ilp::geometry::RayScene rays(scene);
            ilp::candidates::SensorVisibility sees(scene, rays, sensors);

            std::vector<uint8_t> before(cells.size()), after(cells.size());
            std::vector<double> t_before, t_after, t_build;
            for (int r = 0; r < repeat; ++r) {
                double t0 = cpu_seconds();
                ilp::parallel::parallel_chunks(cells.size(), 64, [&](size_t lo, size_t hi) {
                    for (size_t i = lo; i < hi; ++i) before[i] = sees.sees_any_brute_force(cells[i], i);
                });
                t_before.push_back(cpu_seconds() - t0);
                t0 = cpu_seconds();
                ilp::parallel::parallel_chunks(cells.size(), 256, [&](size_t lo, size_t hi) {
                    ilp::candidates::SensorVisibility::Walk walk(sensors.size());
                    for (size_t i = lo; i < hi; ++i) after[i] = sees.sees_any(cells[i], walk);
                });
                t_after.push_back(cpu_seconds() - t0);
                t0 = cpu_seconds();
                ilp::CandidateSet::build(scene, sensors);
                t_build.push_back(cpu_seconds() - t0);
            }
            double b = median(t_before), a = median(t_after);
            std::printf("%-16s %7zu %7zu %8zu %10.3f %10.3f %6.1fx %9s %10.3f\n", pr.name.c_str(), sensors.size(),
                        cells.size(), size_t(std::count(after.begin(), after.end(), uint8_t(1))), b, a,
                        a > 0 ? b / a : 0.0, before == after ? "yes" : "NO", median(t_build));
        } catch (const ilp::Error& e) {
            std::printf("%-16s skipped: %s\n", pr.name.c_str(), e.what());
        }
    }
    return 0;
}
