// The interreflection stage (ilp/gi_stage.hpp): re-fit and refine a direct-light design against a
// GI evaluation of its own lights.
#include "ilp/gi_stage.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <string>

#include "ilp/error.hpp"
#include "ilp/column_source.hpp"
#include "solver/least_squares_system.hpp"
#include "solver/refine.hpp"

namespace ilp {

namespace {

std::string gi_number(double v) {
    std::ostringstream s;
    s.precision(10);
    s << v;
    return s.str();
}

void check_gi_options(const GiStageOptions& o) {
    if (o.max_rounds == 0) throw Error("interreflection stage: max_rounds must be at least 1");
    if (o.max_rounds > 100) throw Error("interreflection stage: max_rounds must be at most 100");
    if (!(o.min_gain >= 0 && o.min_gain < 1))
        throw Error("interreflection stage: min_gain must be in [0, 1), got " + gi_number(o.min_gain));
    if (o.refine && o.refine_sweeps == 0)
        throw Error("interreflection stage: refine_sweeps must be at least 1 when refining");
}

double column_total(const std::vector<std::vector<float>>& cols, const std::vector<solver::Rgb3>& a) {
    double t = 0;
    for (size_t p = 0; p < cols.size(); ++p)
        for (size_t e = 0; e < cols[p].size(); ++e) t += a[p][e % 3] * double(cols[p][e]);
    return t;
}

}  // namespace

EstimatorOptions gi_evaluation_options(const GiEvaluationSettings& s) {
    EstimatorOptions o = {{"samples", std::to_string(s.samples)},
                          {"bounces", std::to_string(s.bounces)},
                          {"seed", std::to_string(s.seed)}};
    if (s.light_paths > 0) o.emplace_back("light_paths", std::to_string(s.light_paths));
    if (s.light_paths > 0 && s.light_connections > 0)
        o.emplace_back("light_connections", std::to_string(s.light_connections));
    if (s.threads > 0) o.emplace_back("threads", std::to_string(s.threads));
    return o;
}

std::vector<std::vector<float>> light_columns(const ColumnSource& source, const std::vector<Vec3>& positions) {
    const size_t sensor_count = source.sensor_count();
    std::vector<std::vector<float>> out(positions.size(), std::vector<float>(3 * sensor_count));
    if (positions.empty() || sensor_count == 0) return out;
    std::vector<float> block(positions.size() * 3 * sensor_count);
    // One call for all lights: the estimator shares its gather paths among them.
    source.columns(positions.data(), positions.size(), block.data());
    for (size_t l = 0; l < positions.size(); ++l)
        std::copy(block.begin() + std::ptrdiff_t(l * 3 * sensor_count),
                  block.begin() + std::ptrdiff_t((l + 1) * 3 * sensor_count), out[l].begin());
    return out;
}

GiStageReport interreflection_stage(const SensorSet& sensors, const CandidateSet& candidates,
                                    const ContributionMatrix& direct_contributions, const ColumnSource& direct,
                                    const ColumnSource& gi, const GiStageOptions& options, LightDesign& design,
                                    const Progress& progress, const ColumnSource* gi_refine) {
    using namespace solver;
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    check_gi_options(options);
    if (sensors.empty()) throw Error("interreflection stage: the goal has no sensors");
    if (direct_contributions.sensors() != sensors.size())
        throw Error("interreflection stage: the contribution matrix has " +
                    std::to_string(direct_contributions.sensors()) + " sensors, the goal " +
                    std::to_string(sensors.size()));
    if (design.lights.empty()) throw Error("interreflection stage: the design has no lights");
    const size_t ns = sensors.size();
    direct.require_sensors(sensors, "interreflection stage (direct source)");
    gi.require_sensors(sensors, "interreflection stage (GI source)");
    if (gi_refine) gi_refine->require_sensors(sensors, "interreflection stage (refinement source)");
    // What refinement moves lights with: the cheap GI estimator, else direct light.
    const ColumnSource& mover = gi_refine ? *gi_refine : direct;
    // Targets and weights (the same system every stage of the search used).
    LeastSquaresSystem system(direct_contributions, sensors, options.threads);

    GiStageReport report;
    report.direct_error = design.error;
    std::vector<Vec3> positions;
    std::vector<int64_t> candidate;
    for (const Light& l : design.lights) {
        positions.push_back(l.position);
        candidate.push_back(l.candidate);
    }
    {
        // What the direct design would give once built: its own fluxes, lit with interreflection.
        const auto cols = light_columns(gi, positions);
        const std::vector<float>& y = system.target();
        const std::vector<float>& w = system.weights3();
        double num = 0, den = 0;
        for (size_t e = 0; e < 3 * ns; ++e) {
            double v = 0;
            for (size_t p = 0; p < cols.size(); ++p) v += double(design.lights[p].flux[int(e % 3)]) * cols[p][e];
            num += w[e] * (v - y[e]) * (v - y[e]);
            den += w[e] * double(y[e]) * y[e];
        }
        report.direct_design_gi_error = den > 0 ? 100.0 * std::sqrt(num / den) : 0.0;
    }

    struct Best {
        PlacedLights lights;
        std::vector<Rgb3> a;
        double error = INFINITY;
        double ratio = 0;
    } best;
    for (size_t round = 0; round < options.max_rounds; ++round) {
        progress.report("gi stage", double(round) / double(options.max_rounds));
        const auto gcols = light_columns(gi, positions);
        PlacedLights placed;
        for (size_t p = 0; p < positions.size(); ++p) placed.add(positions[p], candidate[p], gcols[p]);
        std::vector<Rgb3> a;
        const double err = fit_placed(system, placed, a);
        report.round_errors.push_back(err);
        ++report.rounds;
        const bool improved = err < best.error * (1.0 - options.min_gain);
        if (err < best.error) {
            const auto dcols = light_columns(direct, positions);
            const double gi_total = column_total(gcols, a), direct_total = column_total(dcols, a);
            best.lights = placed;
            best.a = a;
            best.error = err;
            best.ratio = direct_total > 0 ? gi_total / direct_total : 0.0;
        }
        if (round > 0 && !improved) break;
        if (!options.refine || round + 1 == options.max_rounds) break;
        // Refine with the mover's columns plus, held fixed, what the accurate evaluation adds to
        // them at the current positions (the indirect part, or the cheap estimate's deviation).
        const auto dcols = light_columns(mover, positions);
        RefineOptions ro;
        ro.sweeps = options.refine_sweeps;
        ro.addend.resize(positions.size());
        for (size_t p = 0; p < positions.size(); ++p) {
            ro.addend[p].resize(3 * ns);
            for (size_t e = 0; e < 3 * ns; ++e) ro.addend[p][e] = gcols[p][e] - dcols[p][e];
        }
        RefineResult refined = refine_placed(system, candidates, mover, std::move(placed), ro);
        if (refined.placed.size() == 0) break;
        positions = refined.placed.position;
        candidate = refined.placed.candidate;
    }

    design.lights.clear();
    double amax = 0;
    for (const Rgb3& x : best.a) amax = std::max({amax, x[0], x[1], x[2]});
    for (size_t p = 0; p < best.lights.size(); ++p) {
        const Rgb3& x = best.a[p];
        if (!(std::max({x[0], x[1], x[2]}) > 1e-9 * amax)) continue;
        Light l;
        l.position = best.lights.position[p];
        l.candidate = best.lights.candidate[p];
        l.flux = Rgb(float(x[0]), float(x[1]), float(x[2]));
        design.lights.push_back(l);
    }
    design.error = best.error;
    report.gi_error = best.error;
    report.gi_direct_ratio = best.ratio;
    report.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    design.options.emplace_back("gi_max_rounds", std::to_string(options.max_rounds));
    design.options.emplace_back("gi_min_gain", gi_number(options.min_gain));
    design.options.emplace_back("gi_refine", options.refine ? "true" : "false");
    design.options.emplace_back("gi_refine_sweeps", std::to_string(options.refine_sweeps));
    design.timings.push_back({"gi stage", report.seconds});
    progress.report("gi stage", 1.0);
    return report;
}

}  // namespace ilp
