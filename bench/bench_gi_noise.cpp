// bench_gi_noise: how noisy is estimator_pathtrace at its default settings, and what does it cost?
//
// Demo apartment, the 500 sensors of demo/apartment-ground-truth.json. Two designs: the goal's 10
// known lights (0.3 m below the ceiling) and the same lights raised to 5 cm below it (where the
// quick start's mounted lights sit: the ceiling's hot spot next to each light is then the worst
// case for gather paths). For each estimator setting, side by side in one run: the per-sensor
// relative difference |E - E_ref| / E_ref of the design's illuminance (mean of the channels) to a
// converged reference (mean, 95th percentile, max; and the mean signed difference, which shows a
// bias), the CPU time of the design's evaluation, and the CPU time of the contribution matrix at
// the paper's scale (the 500 sensors x about 15,000 admissible candidates, default grid).
//
// The reference is pathtrace with share=1 low_discrepancy=0 (the plain estimator: independent
// of the variance reduction being measured) at --reference-samples paths (default 16,384, 256x
// the default), seed 1000; its own relative standard error per sensor is printed, since it adds
// to every measured difference. A second reference, the new default settings at 16x samples
// (seed 2000), is compared with it (signed mean ~0 says both are unbiased to that precision).
//
// usage: bench_gi_noise [--candidates N (15000; 0 skips the matrix)] [--reference-samples N]
//                       [--matrix-all] (time the matrix for every setting, not only old and new)
//                       [--settings "k=v,k=v;k=v"] (these pathtrace settings instead of the built-in list)
//                       [--dump PREFIX] (per-sensor values of the last setting: PREFIX0.csv, PREFIX1.csv)
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "ilp/candidates.hpp"
#include "ilp/contribution.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/goal.hpp"
#include "ilp/scene.hpp"
#include "ilp/sensor.hpp"

namespace fs = std::filesystem;
using ilp::Vec3;

namespace {

double cpu_now() {
    timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

double wall_now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Design {
    std::string name;
    std::vector<Vec3> positions;
    std::vector<ilp::Rgb> flux;
};

struct Evaluation {
    std::vector<double> value;  // per sensor, mean of the channels
    std::vector<double> error;  // its reported standard error
    double cpu_s = 0;
};

// The design's illuminance per sensor (set_sensors included in the time: it traces the paths).
Evaluation evaluate(ilp::RadianceEstimator& est, const std::vector<ilp::SensorPoint>& sensors, const Design& d) {
    Evaluation e;
    const size_t ns = sensors.size(), nl = d.positions.size();
    std::vector<float> out(nl * ns * 3), err(out.size());
    const double a = cpu_now();
    est.set_sensors(sensors);
    est.estimate(d.positions.data(), nl, 0, ns, out.data(), err.data());
    e.cpu_s = cpu_now() - a;
    e.value.assign(ns, 0.0);
    e.error.assign(ns, 0.0);
    for (size_t s = 0; s < ns; ++s) {
        double var = 0;
        for (size_t l = 0; l < nl; ++l) {
            const float* v = &out[(l * ns + s) * 3];
            const float* u = &err[(l * ns + s) * 3];
            const float f[3] = {d.flux[l].r, d.flux[l].g, d.flux[l].b};
            for (int c = 0; c < 3; ++c) {
                e.value[s] += f[c] * v[c] / 3.0;
                var += std::pow(f[c] * u[c] / 3.0, 2);  // as if independent: an indication only
            }
        }
        e.error[s] = std::sqrt(var);
    }
    return e;
}

struct Difference {
    double mean = 0, p95 = 0, max = 0, signed_mean = 0;
};

Difference compare(const Evaluation& e, const Evaluation& ref) {
    std::vector<double> d;
    Difference r;
    for (size_t s = 0; s < ref.value.size(); ++s) {
        if (!(ref.value[s] > 0)) continue;
        const double rel = (e.value[s] - ref.value[s]) / ref.value[s];
        d.push_back(std::fabs(rel));
        r.signed_mean += rel;
    }
    if (d.empty()) return r;
    r.signed_mean /= double(d.size());
    for (double x : d) r.mean += x;
    r.mean /= double(d.size());
    std::sort(d.begin(), d.end());
    r.p95 = d[std::min(d.size() - 1, size_t(std::ceil(0.95 * double(d.size()))) - 1)];
    r.max = d.back();
    return r;
}

struct Setting {
    std::string label;
    ilp::EstimatorOptions options;
    bool matrix;  // time its contribution matrix too
};

}  // namespace

int main(int argc, char** argv) {
    size_t wanted = 15000;
    long reference_samples = 16384;
    bool matrix_all = false;
    std::string dump;    // per-sensor values of the last setting, as CSV
    std::string custom;  // "k=v,k=v;k=v": these settings instead of the built-in list
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--candidates" && i + 1 < argc)
            wanted = std::strtoul(argv[++i], nullptr, 10);
        else if (a == "--reference-samples" && i + 1 < argc)
            reference_samples = std::strtol(argv[++i], nullptr, 10);
        else if (a == "--matrix-all")
            matrix_all = true;
        else if (a == "--dump" && i + 1 < argc)
            dump = argv[++i];
        else if (a == "--settings" && i + 1 < argc)
            custom = argv[++i];
        else {
            std::fprintf(stderr, "usage: bench_gi_noise [--candidates N] [--reference-samples N] [--matrix-all]\n");
            return 2;
        }
    }
    const std::string dir = std::string(ILP_SOURCE_DIR) + "/demo/";
    if (!fs::exists(dir + "apartment.obj") || !fs::exists(dir + "apartment-ground-truth.json")) {
        std::printf("skipped: demo/apartment.obj or demo/apartment-ground-truth.json absent\n");
        return 0;
    }
    try {
        ilp::PluginRegistry reg;
        const ilp::Scene scene = ilp::Scene::load(dir + "apartment.obj");
        const ilp::Goal goal = ilp::Goal::load(dir + "apartment-ground-truth.json");
        const ilp::SensorSet sensor_set = ilp::sample_sensors(scene, goal);
        const std::vector<ilp::SensorPoint> sensors = ilp::sensor_points(sensor_set);
        std::vector<Design> designs(2);
        designs[0].name = "known lights (0.3 m below ceiling)";
        designs[1].name = "same, 5 cm below ceiling";
        for (const auto& l : goal.lights) {
            designs[0].positions.push_back(l.position);
            designs[1].positions.push_back({l.position.x, 2.55f, l.position.z});
            designs[0].flux.push_back(l.flux);
            designs[1].flux.push_back(l.flux);
        }
        const std::string rs = std::to_string(reference_samples);
        std::printf("demo apartment: %zu sensors; reference pathtrace samples=%s share=1 low_discrepancy=0 seed=1000\n",
                    sensors.size(), rs.c_str());

        const std::vector<Setting> settings = {
            {"old: samples=64, plain", {{"samples", "64"}, {"share", "1"}, {"low_discrepancy", "0"}, {"adaptive", "0"}}, true},
            {"old: samples=128, plain", {{"samples", "128"}, {"share", "1"}, {"low_discrepancy", "0"}, {"adaptive", "0"}}, matrix_all},
            {"sobol only, 64", {{"samples", "64"}, {"share", "1"}, {"adaptive", "0"}}, matrix_all},
            {"share=64 only, 64", {{"samples", "64"}, {"low_discrepancy", "0"}, {"adaptive", "0"}}, matrix_all},
            {"share=16, 64", {{"samples", "64"}, {"share", "16"}, {"adaptive", "0"}}, matrix_all},
            {"share=32, 64", {{"samples", "64"}, {"share", "32"}, {"adaptive", "0"}}, matrix_all},
            {"previous default (sobol, share=64, 64)", {{"adaptive", "0"}}, true},
            {"same, 96 paths each", {{"samples", "96"}, {"adaptive", "0"}}, true},
            {"new default (previous + adaptive=50)", {}, true},
            {"adaptive=50, adaptive_max=8", {{"adaptive_max", "8"}}, matrix_all},
            {"adaptive=100", {{"adaptive", "100"}}, matrix_all},
            {"share=32, 128", {{"samples", "128"}, {"share", "32"}, {"adaptive", "0"}}, matrix_all},
        };

        std::vector<Setting> chosen = settings;
        if (!custom.empty()) {
            chosen.clear();
            size_t at = 0;
            while (at <= custom.size()) {
                const size_t end = std::min(custom.find(';', at), custom.size());
                const std::string one = custom.substr(at, end - at);
                Setting st{one, {}, matrix_all};
                size_t b = 0;
                while (b < one.size()) {
                    const size_t e = std::min(one.find(',', b), one.size());
                    const std::string kv = one.substr(b, e - b);
                    const size_t eq = kv.find('=');
                    if (eq != std::string::npos) st.options.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
                    b = e + 1;
                }
                chosen.push_back(st);
                at = end + 1;
            }
        }
        std::vector<Evaluation> refs;
        for (const Design& d : designs) {
            auto ref = reg.create("pathtrace", {{"samples", rs}, {"share", "1"}, {"low_discrepancy", "0"}, {"adaptive", "0"}, {"seed", "1000"}});
            ref->set_scene(scene);
            refs.push_back(evaluate(*ref, sensors, d));
            std::vector<double> rel;
            for (size_t s = 0; s < sensors.size(); ++s)
                if (refs.back().value[s] > 0) rel.push_back(refs.back().error[s] / refs.back().value[s]);
            std::sort(rel.begin(), rel.end());
            std::printf("  reference for %s: %.1f CPU s; its relative standard error median %.2f %%, p95 %.2f %%\n",
                        d.name.c_str(), refs.back().cpu_s, 100 * rel[rel.size() / 2],
                        100 * rel[size_t(0.95 * double(rel.size()))]);
        }
        {
            auto second = reg.create("pathtrace", {{"samples", "1024"}, {"seed", "2000"}});  // the default's adaptive too
            second->set_scene(scene);
            for (size_t k = 0; k < designs.size(); ++k) {
                const Evaluation e = evaluate(*second, sensors, designs[k]);
                const Difference df = compare(e, refs[k]);
                std::printf("  new default at 1024 samples (seed 2000) vs the reference, %s: mean %.2f %%, p95 %.2f %%, "
                            "max %.2f %%, signed mean %+.2f %% (%.1f CPU s)\n",
                            designs[k].name.c_str(), 100 * df.mean, 100 * df.p95, 100 * df.max,
                            100 * df.signed_mean, e.cpu_s);
            }
        }

        ilp::CandidateSet candidates;
        if (wanted > 0) candidates = ilp::CandidateSet::build_admissible(scene, sensor_set, ilp::CandidateOptions{}, wanted);
        std::printf("\n%-36s %-36s %7s %7s %7s %8s %8s %12s %12s %8s\n", "setting", "design", "mean %", "p95 %",
                    "max %", "signed %", "eval s", "matrix cpu s", "matrix wall s", "x first");
        double first_matrix_cpu = NAN;  // the first timed matrix (the built-in list's old plain 64)
        for (const Setting& st : chosen) {
            auto est = reg.create("pathtrace", st.options);
            est->set_scene(scene);
            double matrix_cpu = NAN, matrix_wall = NAN;
            for (size_t k = 0; k < designs.size(); ++k) {
                const Evaluation e = evaluate(*est, sensors, designs[k]);
                const Difference df = compare(e, refs[k]);
                if (!dump.empty() && &st == &chosen.back()) {
                    FILE* f = std::fopen((dump + std::to_string(k) + ".csv").c_str(), "w");
                    if (f) {
                        std::fprintf(f, "sensor,x,y,z,nx,ny,nz,reference,reference_se,value,value_se\n");
                        for (size_t s = 0; s < sensors.size(); ++s)
                            std::fprintf(f, "%zu,%g,%g,%g,%g,%g,%g,%g,%g,%g,%g\n", s, sensors[s].position.x,
                                         sensors[s].position.y, sensors[s].position.z, sensors[s].normal.x,
                                         sensors[s].normal.y, sensors[s].normal.z, refs[k].value[s], refs[k].error[s],
                                         e.value[s], e.error[s]);
                        std::fclose(f);
                    }
                }
                if (k == 0 && st.matrix && wanted > 0) {
                    const double a = cpu_now(), w = wall_now();
                    const ilp::ContributionMatrix m = ilp::compute_contributions(*est, candidates, sensor_set);
                    matrix_cpu = cpu_now() - a;
                    matrix_wall = wall_now() - w;
                    if (std::isnan(first_matrix_cpu)) first_matrix_cpu = matrix_cpu;
                }
                std::printf("%-36s %-36s %7.2f %7.2f %7.2f %+8.2f %8.2f %12.1f %12.1f %8.2f\n",
                            k == 0 ? st.label.c_str() : "", designs[k].name.c_str(), 100 * df.mean, 100 * df.p95,
                            100 * df.max, 100 * df.signed_mean, e.cpu_s, matrix_cpu, matrix_wall,
                            matrix_cpu / first_matrix_cpu);
                std::fflush(stdout);
            }
        }
        if (wanted > 0)
            std::printf("(matrix: %zu sensors x %zu candidates, compute_contributions (it sets the sensors: paths traced); CPU s is process CPU time)\n",
                        sensors.size(), candidates.size());
    } catch (const ilp::Error& e) {
        std::fprintf(stderr, "bench_gi_noise: %s\n", e.what());
        return 1;
    }
    return 0;
}
