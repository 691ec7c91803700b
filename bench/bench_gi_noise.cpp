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
// The main job's GI evaluation: `ilp solve` searches on direct light and its GI stage evaluates
// only the chosen lights, with the estimator options of ilp::gi_evaluation_options() (8192
// gather paths + 4096 light-side paths per light connected to the sensors and to the gather
// paths' first vertices, 2 bounces, the solve's seed; the library's
// function, the one the CLI calls). Those rows ("main job") evaluate each design through a
// ColumnSource, as the stage does, and compare it both with the plain reference above and with a
// reference that has the light-side paths too (--lp-reference-samples gather + as many light
// paths, the mean of two seeds, 3000 and 4000; half their mutual difference is printed as its
// own error), since the plain reference's own error for lights 5 cm under the ceiling is ~5 %.
// --design FILE adds a design read from a result.json (e.g. the quick start's, `ilp solve --scene
// demo/apartment.obj --goal demo/apartment-goal.json --out FILE`), evaluated at the same 500
// sensors, with the options its solve recorded (gi_estimator_options) as the main job's row.
// The "x old" column of those rows is the evaluation's CPU time over the old plain 64-path
// matrix's of the same run (one evaluation; the stage makes 1 + rounds of them).
//
// usage: bench_gi_noise [--candidates N (15000; 0 skips the matrix)] [--reference-samples N]
//                       [--matrix-all] (time the matrix for every setting, not only old and new)
//                       [--settings "k=v,k=v;k=v"] (these pathtrace settings instead of the built-in list)
//                       [--dump PREFIX] (per-sensor values of the last setting: PREFIX0.csv, PREFIX1.csv)
//                       [--design FILE] (a third design: a result.json's lights)
//                       [--lp-reference-samples N] (16384; 0: no light-path reference)
//                       [--gi-settings "k=v,k=v;k=v"] (the main job's variants: options over the stage's)
//                       [--brief] (of the matrix rows only the old plain 64 and the default)
//                       [--lp-reference-options "k=v,k=v"] (options over the light-path reference's,
//                       e.g. light_connections=1: a quieter reference; the plain reference stays
//                       independent of it)
//                       [--gi-two-seeds] (each main-job row also at seed + 1000: the p95 of
//                       |E_1 - E_2| / sqrt(2) / E_ref is that of one evaluation's own error,
//                       free of the reference's; a bias would not show in it, the signed mean does)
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
#include "ilp/column_source.hpp"
#include "ilp/contribution.hpp"
#include "ilp/design.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/gi_stage.hpp"
#include "ilp/goal.hpp"
#include "ilp/output.hpp"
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

// Per sensor: the design's illuminance from its lights' columns (mean of the channels), and a
// standard error as if the lights' errors were independent (an indication only).
Evaluation combine(const Design& d, size_t ns, const std::vector<float>& out, const std::vector<float>& err) {
    Evaluation e;
    const size_t nl = d.positions.size();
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
                var += std::pow(f[c] * u[c] / 3.0, 2);
            }
        }
        e.error[s] = std::sqrt(var);
    }
    return e;
}

// The design's illuminance per sensor (set_sensors included in the time: it traces the paths).
Evaluation evaluate(ilp::RadianceEstimator& est, const std::vector<ilp::SensorPoint>& sensors, const Design& d) {
    const size_t ns = sensors.size(), nl = d.positions.size();
    std::vector<float> out(nl * ns * 3), err(out.size());
    const double a = cpu_now();
    est.set_sensors(sensors);
    est.estimate(d.positions.data(), nl, 0, ns, out.data(), err.data());
    const double cpu = cpu_now() - a;
    Evaluation e = combine(d, ns, out, err);
    e.cpu_s = cpu;
    return e;
}

// The same through a ColumnSource made for the sensors, the way the GI stage evaluates its lights
// (one call for all lights; binding the sensors, i.e. tracing the gather paths, in the time).
Evaluation evaluate_source(ilp::RadianceEstimator& est, const std::vector<ilp::SensorPoint>& sensors, const Design& d) {
    const size_t ns = sensors.size(), nl = d.positions.size();
    std::vector<float> out(nl * ns * 3), err(out.size());
    const double a = cpu_now();
    const ilp::ColumnSource source(est, sensors);
    source.columns(d.positions.data(), nl, out.data(), err.data());
    const double cpu = cpu_now() - a;
    Evaluation e = combine(d, ns, out, err);
    e.cpu_s = cpu;
    return e;
}

// "k=v,k=v" -> options.
ilp::EstimatorOptions parse_options(const std::string& one) {
    ilp::EstimatorOptions o;
    size_t b = 0;
    while (b < one.size()) {
        const size_t e = std::min(one.find(',', b), one.size());
        const std::string kv = one.substr(b, e - b);
        const size_t eq = kv.find('=');
        if (eq != std::string::npos) o.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
        b = e + 1;
    }
    return o;
}

// `base` with the keys of `over` replaced or added.
ilp::EstimatorOptions override_options(ilp::EstimatorOptions base, const ilp::EstimatorOptions& over) {
    for (const auto& [k, v] : over) {
        bool found = false;
        for (auto& kv : base)
            if (kv.first == k) {
                kv.second = v;
                found = true;
            }
        if (!found) base.emplace_back(k, v);
    }
    return base;
}

std::string options_text(const ilp::EstimatorOptions& o, char sep) {
    std::string t;
    for (const auto& [k, v] : o) t += (t.empty() ? "" : std::string(1, sep)) + k + "=" + v;
    return t;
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
    std::string design_path;  // a third design, from a result.json
    long lp_reference_samples = 16384;
    std::string gi_custom;  // the main job's variants
    bool brief = false;
    bool gi_two_seeds = false;  // the main job's rows also at a second seed: their own noise, reference-free
    std::string lp_reference_options;  // "k=v,k=v" over the light-path reference's options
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
        else if (a == "--design" && i + 1 < argc)
            design_path = argv[++i];
        else if (a == "--lp-reference-samples" && i + 1 < argc)
            lp_reference_samples = std::strtol(argv[++i], nullptr, 10);
        else if (a == "--gi-settings" && i + 1 < argc)
            gi_custom = argv[++i];
        else if (a == "--brief")
            brief = true;
        else if (a == "--gi-two-seeds")
            gi_two_seeds = true;
        else if (a == "--lp-reference-options" && i + 1 < argc)
            lp_reference_options = argv[++i];
        else {
            std::fprintf(stderr, "usage: bench_gi_noise [--candidates N] [--reference-samples N] [--matrix-all] "
                                 "[--settings S] [--dump PREFIX] [--design result.json] [--lp-reference-samples N] "
                                 "[--gi-settings S] [--brief] [--gi-two-seeds] [--lp-reference-options S]\n");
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
        // The main job's estimator options: the GI stage's, as `ilp solve` makes them (its seed 1).
        ilp::EstimatorOptions main_job = ilp::gi_evaluation_options(ilp::GiEvaluationSettings{});
        std::string design_options;  // what the design's solve recorded
        if (!design_path.empty()) {
            const ilp::LightDesign ld = ilp::read_design_json(design_path);
            Design d;
            d.name = "design of " + fs::path(design_path).filename().string();
            for (const ilp::Light& l : ld.lights) {
                d.positions.push_back(l.position);
                d.flux.push_back(l.flux);
            }
            for (const auto& [k, v] : ld.options)
                if (k == "gi_estimator_options") design_options = v;
            std::printf("%s: %zu lights; its solve's gi_estimator_options: '%s'\n", design_path.c_str(),
                        d.positions.size(), design_options.c_str());
            designs.push_back(d);
        }
        std::printf("main job: ilp::gi_evaluation_options(defaults) = '%s'%s\n", options_text(main_job, ' ').c_str(),
                    design_options.empty() ? ""
                    : design_options == options_text(main_job, ' ') ? " (the same as the design's)"
                                                                      : " (NOT the design's)");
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
        if (brief) chosen = {settings.front(), settings[8]};  // old plain 64 and the default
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

        // The main job: the GI stage's evaluation of the chosen lights, against both references.
        std::vector<Evaluation> lp_refs;
        if (lp_reference_samples > 0) {
            const std::string ls = std::to_string(lp_reference_samples);
            std::printf("\nlight-path reference: pathtrace samples=%s light_paths=%s%s%s (the rest default), mean of seeds 3000 and 4000\n",
                        ls.c_str(), ls.c_str(), lp_reference_options.empty() ? "" : " ", lp_reference_options.c_str());
            for (const Design& d : designs) {
                Evaluation pair[2];
                for (int k = 0; k < 2; ++k) {
                    const ilp::EstimatorOptions base = {{"samples", ls}, {"light_paths", ls}, {"seed", k ? "4000" : "3000"},
                                                        {"max_cache_mb", "8192"}};
                    auto ref = reg.create("pathtrace", lp_reference_options.empty()
                                                           ? base
                                                           : override_options(base, parse_options(lp_reference_options)));
                    ref->set_scene(scene);
                    pair[k] = evaluate_source(*ref, sensors, d);
                }
                Evaluation mean = pair[0];
                for (size_t s = 0; s < sensors.size(); ++s) {
                    mean.value[s] = 0.5 * (pair[0].value[s] + pair[1].value[s]);
                    mean.error[s] = 0.5 * std::hypot(pair[0].error[s], pair[1].error[s]);
                }
                mean.cpu_s = pair[0].cpu_s + pair[1].cpu_s;
                // Half the two seeds' difference has the mean's own standard deviation.
                Evaluation half = pair[0];
                for (size_t s = 0; s < sensors.size(); ++s)
                    half.value[s] = mean.value[s] + 0.5 * (pair[0].value[s] - pair[1].value[s]);
                const Difference own = compare(half, mean);
                std::vector<double> rel;
                for (size_t s = 0; s < sensors.size(); ++s)
                    if (mean.value[s] > 0) rel.push_back(mean.error[s] / mean.value[s]);
                std::sort(rel.begin(), rel.end());
                const size_t k = designs.size() > 0 ? size_t(&d - designs.data()) : 0;
                const Difference vs_plain = compare(refs[k], mean);
                std::printf("  %s: %.1f CPU s; its own error (half the seeds' difference) mean %.2f %%, p95 %.2f %%, max %.2f %%; "
                            "reported standard error median %.2f %%, p95 %.2f %%; the plain reference against it: mean %.2f %%, "
                            "p95 %.2f %%, signed %+.2f %%\n",
                            d.name.c_str(), mean.cpu_s, 100 * own.mean, 100 * own.p95, 100 * own.max,
                            100 * rel[rel.size() / 2], 100 * rel[size_t(0.95 * double(rel.size()))], 100 * vs_plain.mean,
                            100 * vs_plain.p95, 100 * vs_plain.signed_mean);
                lp_refs.push_back(mean);
            }
        }
        struct GiRow {
            std::string label;
            ilp::EstimatorOptions options;
        };
        std::vector<GiRow> gi_rows = {{"main job (GI stage's evaluation)", main_job}};
        const char* default_variants =
            "light_paths=0;samples=1024;light_paths=16384;samples=16384;samples=8192,light_paths=8192;"
            "samples=16384,light_paths=16384";
        const std::string variants = gi_custom.empty() ? std::string(default_variants) : gi_custom;
        for (size_t at = 0; at < variants.size();) {
            const size_t end = std::min(variants.find(';', at), variants.size());
            const std::string one = variants.substr(at, end - at);
            if (!one.empty()) gi_rows.push_back({"  " + one, override_options(main_job, parse_options(one))});
            at = end + 1;
        }
        std::printf("\n%-36s %-36s %29s   %29s %8s %8s%s\n", "main job's GI evaluation", "design",
                    "vs plain ref: mean  p95  max signed", "vs light-path ref: mean p95 max signed", "eval s",
                    "x first", gi_two_seeds ? "   two seeds: own mean  p95  max" : "");
        for (const GiRow& row : gi_rows) {
            auto est = reg.create("pathtrace", row.options);
            est->set_scene(scene);
            for (size_t k = 0; k < designs.size(); ++k) {
                const Evaluation e = evaluate_source(*est, sensors, designs[k]);
                const Difference a = compare(e, refs[k]);
                Difference b;
                if (k < lp_refs.size()) b = compare(e, lp_refs[k]);
                std::printf("%-36s %-36s %7.2f %6.2f %6.2f %+7.2f   %7.2f %6.2f %6.2f %+7.2f %8.2f %8.3f",
                            k == 0 ? row.label.c_str() : "", designs[k].name.c_str(), 100 * a.mean, 100 * a.p95,
                            100 * a.max, 100 * a.signed_mean, 100 * b.mean, 100 * b.p95, 100 * b.max,
                            100 * b.signed_mean, e.cpu_s, e.cpu_s / first_matrix_cpu);
                if (gi_two_seeds) {
                    long long seed = 1;
                    for (const auto& [key, v] : row.options)
                        if (key == "seed") seed = std::atoll(v.c_str());
                    auto other = reg.create("pathtrace", override_options(row.options, {{"seed", std::to_string(seed + 1000)}}));
                    other->set_scene(scene);
                    const Evaluation e2 = evaluate_source(*other, sensors, designs[k]);
                    // E_1 + (E_1 - E_2) / sqrt(2) - E_ref against E_ref: one evaluation's error, drawn
                    // from the two seeds' difference (the same spread when the errors are independent).
                    const Evaluation& r = k < lp_refs.size() ? lp_refs[k] : refs[k];
                    Evaluation own = r;
                    for (size_t s = 0; s < sensors.size(); ++s)
                        own.value[s] = r.value[s] + (e.value[s] - e2.value[s]) / std::sqrt(2.0);
                    const Difference o = compare(own, r);
                    std::printf("   %7.2f %6.2f %6.2f", 100 * o.mean, 100 * o.p95, 100 * o.max);
                }
                std::printf("\n");
                std::fflush(stdout);
            }
            if (&row == &gi_rows.front()) std::printf("  (options: %s)\n", options_text(row.options, ' ').c_str());
        }
    } catch (const ilp::Error& e) {
        std::fprintf(stderr, "bench_gi_noise: %s\n", e.what());
        return 1;
    }
    return 0;
}
