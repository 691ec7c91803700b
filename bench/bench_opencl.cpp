// Contribution-matrix throughput of estimator_opencl next to estimator_direct (Embree), on the
// same scenes and the same inputs in the same run: demo/apartment.obj and every scene under
// ../shared/scenes, 10,000 lights x 1,000 floor sensors by default, median of 3.
//
// Also measures the first kernel build: POCL_CACHE_DIR is pointed at a fresh empty folder
// before OpenCL is touched, so the first create() pays PoCL's full LLVM compile and the second
// one shows what PoCL's disk cache leaves (set ILP_BENCH_KEEP_POCL_CACHE=1 to use the normal one).
//
//   bench_opencl [--lights N] [--sensors N] [--repeats N] [--option key=value]... [scene.obj ...]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <time.h>
#include <unistd.h>

#include "bench_inputs.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/scene.hpp"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

using ilp::bench::Inputs;
using ilp::bench::sample_inputs;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

// Process CPU time: on a shared, loaded machine wall time measures the neighbours as much as
// the estimator, so rays per CPU-second is reported beside rays per wall-second.
double cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

struct Timing {
    double set_scene = 0, median = 0, median_cpu = 0;
    std::vector<float> out;
};

Timing measure(ilp::RadianceEstimator& e, const ilp::Scene& scene, const Inputs& in, int repeats) {
    Timing t;
    auto t0 = Clock::now();
    e.set_scene(scene);
    e.set_sensors(in.sensors);
    t.set_scene = seconds_since(t0);
    t.out.assign(in.lights.size() * in.sensors.size() * 3, 0.0f);
    std::vector<double> runs, cpu;
    for (int r = 0; r < repeats; ++r) {
        t0 = Clock::now();
        double c0 = cpu_seconds();
        e.estimate(in.lights.data(), in.lights.size(), 0, in.sensors.size(), t.out.data(), nullptr);
        cpu.push_back(cpu_seconds() - c0);
        runs.push_back(seconds_since(t0));
    }
    std::sort(runs.begin(), runs.end());
    std::sort(cpu.begin(), cpu.end());
    t.median = runs[runs.size() / 2];
    t.median_cpu = cpu[cpu.size() / 2];
    return t;
}

// FNV-1a (64-bit) of the output's bytes: equal hashes from two plugin builds mean byte-identical
// blocks (what the visibility difference to direct alone cannot show).
unsigned long long fnv1a(const std::vector<float>& v) {
    unsigned long long h = 1469598103934665603ull;
    const unsigned char* p = reinterpret_cast<const unsigned char*>(v.data());
    for (size_t i = 0; i < v.size() * sizeof(float); ++i) {
        h ^= p[i];
        h *= 1099511628211ull;
    }
    return h;
}

}  // namespace

int main(int argc, char** argv) {
    size_t lights = 10000, sensors = 1000;
    int repeats = 3;
    ilp::EstimatorOptions ocl_options;
    std::vector<std::string> scenes;
    for (int i = 1; i < argc; ++i) {
        std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) {
                std::fprintf(stderr, "%s needs a value\n", a.c_str());
                std::exit(2);
            }
            return argv[++i];
        };
        if (a == "--lights") lights = std::stoul(next());
        else if (a == "--sensors") sensors = std::stoul(next());
        else if (a == "--repeats") repeats = std::max(1, std::stoi(next()));
        else if (a == "--option") ocl_options.push_back(ilp::parse_estimator_option(next()));
        else scenes.push_back(a);
    }

    std::string cache_note = "PoCL's usual kernel cache";
    std::string fresh_cache;
    if (!std::getenv("ILP_BENCH_KEEP_POCL_CACHE")) {
        std::string tmpl = (fs::temp_directory_path() / "ilp_bench_pocl.XXXXXX").string();
        std::vector<char> buf(tmpl.begin(), tmpl.end());
        buf.push_back('\0');
        if (mkdtemp(buf.data())) {
            fresh_cache = buf.data();
            setenv("POCL_CACHE_DIR", fresh_cache.c_str(), 1);  // before anything loads OpenCL
            cache_note = "a fresh, empty POCL_CACHE_DIR";
        }
    }

    try {
        ilp::PluginRegistry registry;
        auto t0 = Clock::now();
        auto ocl = registry.create("opencl", ocl_options);
        double cold = seconds_since(t0);
        t0 = Clock::now();
        { auto second = registry.create("opencl", ocl_options); }
        double warm = seconds_since(t0);
        auto direct = registry.create("direct");
        std::string details;
        for (const auto& r : registry.records())
            if (r.info.name == "opencl") details = r.info.details;
        std::printf("estimator_opencl devices:\n%s\n", details.c_str());
        std::printf("opencl create() incl. kernel build: first %.3f s (%s), second %.3f s (cache hit)\n\n",
                    cold, cache_note.c_str(), warm);

        if (scenes.empty()) {
            std::string demo = std::string(ILP_SOURCE_DIR) + "/demo/apartment.obj";
            if (fs::exists(demo)) scenes.push_back(demo);
            else std::printf("note: %s absent\n", demo.c_str());
            fs::path root = ILP_SHARED_SCENES;
            std::vector<std::string> shared;
            if (fs::is_directory(root)) {
                for (const auto& dir : fs::directory_iterator(root))
                    if (dir.is_directory())
                        for (const auto& f : fs::directory_iterator(dir.path()))
                            if (f.path().extension() == ".obj") shared.push_back(f.path().string());
            } else {
                std::printf("note: shared scenes folder %s absent: only the demo is measured\n",
                            root.string().c_str());
            }
            std::sort(shared.begin(), shared.end());
            scenes.insert(scenes.end(), shared.begin(), shared.end());
        }

        std::printf("%zu lights x %zu sensors per scene, median of %d; Mpairs/s counts every (light, sensor)"
                    " entry, Mrays/s only the front-facing ones that trace a shadow ray, Mrays/cpu per CPU-second of this process;"
                    " ratio = opencl speed / direct speed (wall), cpu rat = the same in CPU time\n\n",
                    lights, sensors, repeats);
        std::printf("%-24s %9s %6s | %8s %8s %8s %9s | %8s %8s %8s %9s | %7s %7s %9s\n", "scene",
                    "triangles", "front", "direct s", "Mpairs/s", "Mrays/s", "Mrays/cpu", "opencl s",
                    "Mpairs/s", "Mrays/s", "Mrays/cpu", "ratio", "cpu rat", "vis.diff%");
        for (const auto& path : scenes) {
            ilp::Scene scene = ilp::Scene::load(path);
            Inputs in = sample_inputs(scene, lights, sensors, 2024);
            size_t front = 0;
            for (const auto& l : in.lights)
                for (const auto& s : in.sensors)
                    if (ilp::dot(s.normal, l - s.position) > 0) ++front;
            Timing d = measure(*direct, scene, in, repeats);
            Timing o = measure(*ocl, scene, in, repeats);
            size_t differs = 0;
            for (size_t i = 0; i < d.out.size(); i += 3) differs += (d.out[i] > 0) != (o.out[i] > 0);
            const double pairs = double(lights) * double(sensors);
            std::printf("%-24s %9zu %5.1f%% | %8.3f %8.2f %8.2f %9.2f | %8.3f %8.2f %8.2f %9.2f | %7.3f %7.3f %9.4f\n",
                        fs::path(path).filename().string().c_str(), scene.triangle_count(),
                        100.0 * double(front) / pairs, d.median, pairs / d.median * 1e-6,
                        double(front) / d.median * 1e-6, double(front) / d.median_cpu * 1e-6, o.median,
                        pairs / o.median * 1e-6, double(front) / o.median * 1e-6,
                        double(front) / o.median_cpu * 1e-6, d.median / o.median, d.median_cpu / o.median_cpu,
                        100.0 * double(differs) / pairs);
            std::printf("%-24s set_scene+set_sensors: direct %.3f s, opencl %.3f s (BVH build + upload);"
                        " opencl output hash %016llx\n",
                        "", d.set_scene, o.set_scene, fnv1a(o.out));
            // The solver's refinement asks for one light at a time over varying sensor ranges:
            // per-call overhead (launch, transfer, any per-shape recompilation) shows up here.
            const int calls = 40;
            double small[2] = {0, 0};
            std::vector<float> buf(in.sensors.size() * 3);
            ilp::RadianceEstimator* both[2] = {direct.get(), ocl.get()};
            for (int which = 0; which < 2; ++which) {
                auto c0 = Clock::now();
                for (int c = 0; c < calls; ++c) {
                    size_t n = in.sensors.size() - size_t(c) * (in.sensors.size() / (2 * calls));
                    both[which]->estimate(&in.lights[size_t(c)], 1, 0, n, buf.data(), nullptr);
                }
                small[which] = seconds_since(c0) / calls;
            }
            std::printf("%-24s one-light calls (%d sensor counts): direct %.3f ms, opencl %.3f ms per call\n", "",
                        calls, 1e3 * small[0], 1e3 * small[1]);
            std::fflush(stdout);
        }
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_opencl: %s\n", e.what());
        if (!fresh_cache.empty()) fs::remove_all(fresh_cache);
        return 1;
    }
    if (!fresh_cache.empty()) {
        std::error_code ec;
        fs::remove_all(fresh_cache, ec);
    }
    return 0;
}
