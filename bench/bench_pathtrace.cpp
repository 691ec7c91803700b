// bench_pathtrace: how fast does estimator_pathtrace fill a contribution matrix?
//
// For the demo apartment and each shared scene present: 2,000 random lights inside the scene
// bounds x 500 floor-ish sensors (random points on upward-facing low triangles), samples=32,
// bounces = 0, 1, 2, threads=2. Prints the time to trace the gather paths (set_sensors), the
// time to connect them to the lights (estimate), matrix entries/s and shadow rays/s, with
// estimator_direct on the same inputs as the bounces=0 baseline. Shadow rays are counted by the
// plugin itself (ILP_PATHTRACE_STATS, read back from stderr), so rays/s is exact, not a guess.
//
// Then the paper's GI correctness experiment on the demo apartment: targets from the known
// lights of demo/apartment-ground-truth.json through a high-sample pathtrace (the reference),
// solved once with estimator_direct (ignoring indirect light) and once with a low-sample
// pathtrace; every design's error is re-evaluated under the reference, independent seeds, so
// common random numbers cannot flatter the pathtrace solve.
//
// usage: bench_pathtrace [--no-gi | --gi-only] [scene.obj ...]
//        (default scenes: demo/apartment.obj + ILP_SHARED_SCENES)
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "bench_inputs.hpp"
#include "ilp/candidates.hpp"
#include "ilp/contribution.hpp"
#include "ilp/design.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/goal.hpp"
#include "ilp/ground_truth.hpp"
#include "ilp/scene.hpp"
#include "ilp/solver.hpp"

namespace fs = std::filesystem;
using ilp::Vec3;

namespace {

constexpr size_t kLights = 2000, kSensors = 500;
constexpr int kSamples = 32;

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// Process CPU time: on a shared, oversubscribed machine wall time says little, while rays per
// CPU-second times the thread count is what an idle machine would deliver.
double cpu_now() {
    timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

// Runs fn with stderr sent to a temporary file and returns what was written there.
template <class F>
std::string capture_stderr(F&& fn) {
    std::fflush(stderr);
    char path[] = "/tmp/bench_pathtrace_XXXXXX";
    int fd = mkstemp(path);
    if (fd < 0) {
        fn();
        return "";
    }
    int saved = dup(2);
    dup2(fd, 2);
    try {
        fn();
    } catch (...) {
        std::fflush(stderr);
        dup2(saved, 2);
        close(saved);
        close(fd);
        unlink(path);
        throw;
    }
    std::fflush(stderr);
    dup2(saved, 2);
    close(saved);
    close(fd);
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    unlink(path);
    return text.str();
}

unsigned long long field(const std::string& log, const std::string& key) {
    unsigned long long total = 0;
    for (size_t at = log.find(key); at != std::string::npos; at = log.find(key, at + 1))
        total += std::strtoull(log.c_str() + at + key.size(), nullptr, 10);
    return total;
}

// Mean wall time of the calls Nelder-Mead refinement makes: one light, every sensor.
// Returns CPU milliseconds per call (wall time is meaningless on an oversubscribed machine).
double one_light_ms(ilp::RadianceEstimator& est, const std::vector<Vec3>& lights,
                    std::vector<float>& out) {
    constexpr int kCalls = 50;
    const double a = cpu_now();
    for (int k = 0; k < kCalls; ++k) est.estimate(&lights[k], 1, 0, kSensors, out.data(), nullptr);
    return (cpu_now() - a) / kCalls * 1e3;
}

struct Row {
    std::string scene;
    size_t triangles;
    std::string estimator;
    double trace_s, estimate_s, entries_per_s, rays_per_s, vertices_per_path;
    double estimate_cpu_s = NAN;
    double one_light_ms = NAN;  // one estimate() call with a single light, all sensors (refinement)
};

void bench_scene(const ilp::PluginRegistry& reg, const std::string& path, std::vector<Row>& rows) {
    setenv("ILP_PATHTRACE_STATS", "1", 1);  // the plugin reports the rays it traced
    const double t0 = now();
    ilp::Scene scene = ilp::Scene::load(path);
    std::printf("%s: %zu triangles, loaded in %.2f s\n", fs::path(path).filename().c_str(),
                scene.triangle_count(), now() - t0);
    std::mt19937_64 rng(12345);
    const auto sensors = ilp::bench::low_floor_sensors(scene, kSensors, rng);
    const auto lights = ilp::bench::lights_in_inner_bounds(scene.bounds(), kLights, rng);
    const double entries = double(kLights) * double(kSensors);
    std::vector<float> out(kLights * kSensors * 3), err(out.size());

    {  // baseline: estimator_direct on the same inputs
        auto est = reg.create("direct", {{"threads", "2"}});
        est->set_scene(scene);
        est->set_sensors(sensors);
        const double a = now(), ca = cpu_now();
        est->estimate(lights.data(), kLights, 0, kSensors, out.data(), nullptr);
        const double t = now() - a, ct = cpu_now() - ca;
        rows.push_back({fs::path(path).stem().string(), scene.triangle_count(), "direct", 0.0, t,
                        entries / t, NAN, 0.0, ct, one_light_ms(*est, lights, out)});
    }
    for (int bounces : {0, 1, 2}) {
        auto est = reg.create("pathtrace", {{"threads", "2"},
                                            {"bounces", std::to_string(bounces)},
                                            {"samples", std::to_string(kSamples)}});
        est->set_scene(scene);
        double trace = 0, estimate = 0, estimate_cpu = 0;
        const std::string trace_log = capture_stderr([&] {
            const double a = now();
            est->set_sensors(sensors);
            trace = now() - a;
        });
        const std::string log = capture_stderr([&] {
            const double a = now(), ca = cpu_now();
            est->estimate(lights.data(), kLights, 0, kSensors, out.data(), err.data());
            estimate = now() - a;
            estimate_cpu = cpu_now() - ca;
        });
        const double rays = double(field(log, "shadow_rays="));
        const double vertices = double(field(trace_log, "vertices="));
        rows.push_back({fs::path(path).stem().string(), scene.triangle_count(),
                        "pathtrace b=" + std::to_string(bounces), trace, estimate, entries / estimate,
                        rays / estimate, vertices / (double(kSensors) * kSamples), estimate_cpu,
                        one_light_ms(*est, lights, out)});
    }
}

void gi_experiment(const ilp::PluginRegistry& reg) {
    unsetenv("ILP_PATHTRACE_STATS");  // thousands of refinement calls: no per-call log here
    const std::string dir = std::string(ILP_SOURCE_DIR) + "/demo/";
    if (!fs::exists(dir + "apartment.obj") || !fs::exists(dir + "apartment-ground-truth.json")) {
        std::printf("\nGI experiment skipped: demo/apartment.obj or apartment-ground-truth.json absent\n");
        return;
    }
    const ilp::Scene scene = ilp::Scene::load(dir + "apartment.obj");
    const ilp::Goal goal = ilp::Goal::load(dir + "apartment-ground-truth.json");
    std::vector<ilp::Light> truth;
    for (const auto& l : goal.lights) truth.push_back({l.position, l.flux, -1});

    const ilp::EstimatorOptions ref_options = {{"bounces", "2"}, {"samples", "4096"}, {"seed", "1000"}};
    auto reference = reg.create("pathtrace", ref_options);
    reference->set_scene(scene);
    ilp::SensorSet sensors = ilp::sample_sensors(scene, goal);
    double t = now();
    ilp::apply_ground_truth(goal, *reference, sensors);
    std::printf("\nGI experiment: %zu known lights, %zu sensors, reference pathtrace bounces=2 "
                "samples=4096 seed=1000 (%.1f s)\n", truth.size(), sensors.size(), now() - t);
    const ilp::CandidateSet candidates = ilp::CandidateSet::build(scene, sensors);

    struct Setup {
        std::string label, name;
        ilp::EstimatorOptions options;
        bool solve;  // false: only the known lights' error (cheap), to compare estimators
    };
    auto pt = [](const char* samples, const char* radius) {
        return ilp::EstimatorOptions{{"bounces", "2"}, {"samples", samples}, {"seed", "1"},
                                     {"light_radius", radius}};
    };
    const std::vector<Setup> setups = {
        {"direct", "direct", {}, true},
        {"pathtrace N=16", "pathtrace", pt("16", "0"), true},
        {"pathtrace N=64", "pathtrace", pt("64", "0"), false},
        {"pt N=256", "pathtrace", pt("256", "0"), false},
        {"pt N=16 r=0.5", "pathtrace", pt("16", "0.5"), false},
        {"pt N=16 r=0.25", "pathtrace", pt("16", "0.25"), false},
        {"pt N=64 r=0.25", "pathtrace", pt("64", "0.25"), false},
        {"pt N=256 r=0.25", "pathtrace", pt("256", "0.25"), false},
    };
    std::printf("%-16s %7s %12s %14s %14s %10s %10s %9s\n", "solved with", "lights", "own error %",
                "vs reference %", "truth, own %", "matrix s", "solve s", "total s");
    for (const Setup& setup : setups) {
        auto est = reg.create(setup.name, setup.options);
        est->set_scene(scene);
        if (!setup.solve) {
            std::printf("%-16s %7s %12s %14s %14.2f\n", setup.label.c_str(), "-", "-", "-",
                        ilp::design_error(sensors, truth, ilp::ColumnSource(*est, sensors)));
            continue;
        }
        const double a = now();
        const ilp::ContributionMatrix m = ilp::compute_contributions(*est, candidates, sensors);
        const double b = now();
        ilp::LightDesign d = ilp::solve(sensors, candidates, m, ilp::ColumnSource(*est, sensors));
        const double c = now();
        // The known lights under the solving estimator: its noise floor (0 for an exact one
        // that models the same light transport; large for direct, which misses the GI).
        const double floor = ilp::design_error(sensors, truth, ilp::ColumnSource(*est, sensors));
        const double vs_reference = ilp::design_error(sensors, d.lights, ilp::ColumnSource(*reference, sensors));
        std::printf("%-16s %7zu %12.2f %14.2f %14.2f %10.1f %10.1f %9.1f\n", setup.label.c_str(),
                    d.lights.size(), d.error, vs_reference, floor, b - a, c - b, c - a);
    }
    std::printf("(own error: as the solver measured it with its estimator; vs reference: the design's\n"
                " lights re-evaluated with the reference pathtrace; truth, own: the known lights under\n"
                " this estimator against the reference targets, i.e. its noise plus bias; r = light_radius.)\n");
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<std::string> scenes;
    bool gi = true, matrix = true;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--no-gi")
            gi = false;
        else if (a == "--gi-only")
            matrix = false;
        else
            scenes.push_back(a);
    }
    ilp::PluginRegistry reg;
    if (!matrix) {
        gi_experiment(reg);
        return 0;
    }
    if (scenes.empty()) {
        const std::string demo = std::string(ILP_SOURCE_DIR) + "/demo/apartment.obj";
        if (fs::exists(demo))
            scenes.push_back(demo);
        else
            std::printf("skipped: %s is absent\n", demo.c_str());
        const fs::path shared = ILP_SHARED_SCENES;
        if (!fs::is_directory(shared)) {
            std::printf("skipped: the shared scenes folder %s is absent\n", shared.c_str());
        } else {
            std::vector<std::string> found;
            for (const auto& dir : fs::directory_iterator(shared))
                if (dir.is_directory())
                    for (const auto& f : fs::directory_iterator(dir.path()))
                        if (f.path().extension() == ".obj") found.push_back(f.path().string());
            std::sort(found.begin(), found.end());
            scenes.insert(scenes.end(), found.begin(), found.end());
        }
    }
    std::vector<Row> rows;
    for (const auto& s : scenes) {
        try {
            bench_scene(reg, s, rows);
        } catch (const ilp::Error& e) {
            std::printf("skipped %s: %s\n", s.c_str(), e.what());
        }
    }
    std::printf("\n%zu lights x %zu sensors, samples=%d, threads=2\n", kLights, kSensors, kSamples);
    std::printf("%-14s %9s %-14s %8s %10s %9s %10s %8s %10s %10s %9s %14s\n", "scene", "triangles",
                "estimator", "trace s", "estimate s", "cpu s", "entries/s", "Mrays/s",
                "Mrays/cpus", "verts/path", "vs direct", "1-light cpu ms");
    double direct_cpu = 0;
    for (const Row& r : rows) {
        if (r.estimator == "direct") direct_cpu = r.estimate_cpu_s;
        const double rays = r.rays_per_s * r.estimate_s;
        std::printf("%-14s %9zu %-14s %8.3f %10.3f %9.3f %10.3g %8.2f %10.2f %10.2f %9.3f %14.2f\n",
                    r.scene.substr(0, 14).c_str(), r.triangles, r.estimator.c_str(), r.trace_s,
                    r.estimate_s, r.estimate_cpu_s, r.entries_per_s, r.rays_per_s / 1e6,
                    rays / r.estimate_cpu_s / 1e6, r.vertices_per_path, direct_cpu / r.estimate_cpu_s,
                    r.one_light_ms);
    }
    std::printf("(Mrays/cpus: shadow rays per CPU-second, x2 on an idle 2-core machine. direct's rays are\n"
                " not counted here (bench_direct does). 'vs direct': estimator_direct's CPU time over\n"
                " this row's, on the same scene and matrix. 1-light cpu ms: one estimate() call with a single\n"
                " light and all sensors, as Nelder-Mead refinement makes thousands of.)\n");
    if (gi) gi_experiment(reg);
    return 0;
}
