// The interreflection stage for luminaire designs (gi_stage.hpp): trace the chosen luminaires
// with the GI estimator, re-fit their fluxes within their ratings, switch off what falls below
// flux_min, and bring the schedule up to date.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <vector>

#include "ilp/contribution.hpp"
#include "ilp/error.hpp"
#include "ilp/column_source.hpp"
#include "ilp/gi_stage.hpp"
#include "ilp/luminaire.hpp"
#include "solver/bounded_nnls.hpp"

namespace ilp {
namespace {

// Irradiance per unit flux of every light of the design at every sensor, through its emission.
std::vector<float> luminaire_columns(const ColumnSource& source, const std::vector<Light>& lights,
                                     const std::vector<LightEmission>& emission, size_t ns) {
    std::vector<Vec3> positions;
    for (const Light& l : lights) positions.push_back(l.position);
    std::vector<float> block(lights.size() * 3 * ns);
    if (!lights.empty())
        source.emission_columns(positions.data(), emission.data(), lights.size(), 0, ns, block.data());
    return block;
}

// Relative weighted L2 error (%) of fluxes `x` (per light, per channel) on `columns`.
double luminaire_fit_error(const SensorSet& sensors, const std::vector<float>& columns, const std::vector<Rgb>& x) {
    const size_t ns = sensors.size();
    double num = 0, den = 0;
    for (size_t i = 0; i < ns; ++i)
        for (int c = 0; c < 3; ++c) {
            double v = 0;
            for (size_t l = 0; l < x.size(); ++l) v += double(x[l][c]) * columns[(l * ns + i) * 3 + size_t(c)];
            const double y = sensors[i].target[c], w = sensors[i].weight;
            num += w * (v - y) * (v - y);
            den += w * y * y;
        }
    return den > 0 ? 100.0 * std::sqrt(num / den) : 0.0;
}

// Fluxes of the lights in `on` (indices into the design) within [0, upper]: one flux per light
// for all three channels together (a luminaire's light has the colour of its lamp; dimming scales
// it, it cannot tint it), fitted to the three channels' residuals at once.
std::vector<Rgb> bounded_fit(const SensorSet& sensors, const std::vector<float>& columns, const std::vector<size_t>& on,
                             const std::vector<double>& upper_all, size_t k_all) {
    const size_t ns = sensors.size(), k = on.size();
    std::vector<Rgb> flux(k_all, Rgb(0, 0, 0));
    std::vector<double> G(k * k, 0.0), b(k, 0.0), upper(k), x(k, 0.0);
    double yy = 0;
    for (size_t i = 0; i < ns; ++i)
        for (int c = 0; c < 3; ++c) yy += double(sensors[i].weight) * sensors[i].target[c] * sensors[i].target[c];
    for (size_t p = 0; p < k; ++p) {
        upper[p] = upper_all[on[p]];
        const float* u = &columns[on[p] * ns * 3];
        for (size_t i = 0; i < ns; ++i)
            for (int c = 0; c < 3; ++c) b[p] += double(sensors[i].weight) * u[3 * i + size_t(c)] * sensors[i].target[c];
        for (size_t q = 0; q <= p; ++q) {
            const float* v = &columns[on[q] * ns * 3];
            double g = 0;
            for (size_t e = 0; e < 3 * ns; ++e) g += double(sensors[e / 3].weight) * u[e] * v[e];
            G[p * k + q] = G[q * k + p] = g;
        }
    }
    if (k > 0) solver::bounded_nnls_gram(G.data(), b.data(), upper.data(), k, x.data(), 1e-10, std::sqrt(yy));
    for (size_t p = 0; p < k; ++p) flux[on[p]] = Rgb(float(x[p]), float(x[p]), float(x[p]));
    return flux;
}

}  // namespace

GiStageReport interreflection_stage_luminaires(const SensorSet& sensors, const std::vector<Luminaire>& luminaires,
                                               const ColumnSource& direct_source, const ColumnSource& gi_source,
                                               LightDesign& design,
                                               const Progress& progress) {
    using Clock = std::chrono::steady_clock;
    const auto t0 = Clock::now();
    if (sensors.empty()) throw Error("interreflection stage: the goal has no sensors");
    if (design.lights.empty()) throw Error("interreflection stage: the design has no lights");
    const size_t ns = sensors.size(), k = design.lights.size();
    direct_source.require_sensors(sensors, "interreflection stage (direct source)");
    gi_source.require_sensors(sensors, "interreflection stage (GI source)");
    const auto profiles = std::make_shared<const std::vector<EmissionProfile>>(luminaire_profiles(luminaires));
    const ColumnSource direct = direct_source.with_profiles(profiles), gi = gi_source.with_profiles(profiles);
    const std::vector<LightEmission> emission = design_emission(design.lights, luminaires);
    progress.report("gi stage", 0.0);
    const std::vector<float> dcols = luminaire_columns(direct, design.lights, emission, ns);
    const std::vector<float> gcols = luminaire_columns(gi, design.lights, emission, ns);
    progress.check();

    GiStageReport report;
    std::vector<Rgb> before(k);
    std::vector<double> upper(k), lower(k), watts(k);
    std::vector<int> type(k);
    for (size_t l = 0; l < k; ++l) {
        before[l] = design.lights[l].flux;
        type[l] = find_luminaire(luminaires, design.lights[l].luminaire);
        if (type[l] < 0) throw Error("interreflection stage: light " + std::to_string(l) + " names no luminaire of the goal");
        upper[l] = luminaires[size_t(type[l])].flux_max;
        lower[l] = luminaires[size_t(type[l])].flux_min;
        watts[l] = luminaires[size_t(type[l])].watts;
    }
    report.direct_error = luminaire_fit_error(sensors, dcols, before);
    report.direct_design_gi_error = luminaire_fit_error(sensors, gcols, before);

    // Re-fit within the ratings; switch off the weakest light left below its flux_min (or dark),
    // one at a time, until every light that stays on is within [flux_min, flux_max].
    std::vector<size_t> on(k);
    for (size_t l = 0; l < k; ++l) on[l] = l;
    std::vector<Rgb> flux = bounded_fit(sensors, gcols, on, upper, k);
    for (;;) {
        size_t worst = on.size();
        double worst_share = 1.0;
        for (size_t p = 0; p < on.size(); ++p) {
            const size_t l = on[p];
            const double peak = std::max({double(flux[l].r), double(flux[l].g), double(flux[l].b)});
            const double need = std::max(lower[l], 0.0);
            if (peak <= 0 || peak < need) {
                const double share = need > 0 ? peak / need : 0.0;
                if (worst == on.size() || share < worst_share) {
                    worst = p;
                    worst_share = share;
                }
            }
        }
        if (worst == on.size() || on.size() == 1) break;
        on.erase(on.begin() + std::ptrdiff_t(worst));
        flux = bounded_fit(sensors, gcols, on, upper, k);
    }
    report.gi_error = luminaire_fit_error(sensors, gcols, flux);
    report.round_errors.push_back(report.gi_error);
    report.rounds = 1;
    double gi_total = 0, direct_total = 0;
    for (size_t i = 0; i < 3 * ns; ++i)
        for (size_t l : on) {
            gi_total += double(flux[l][int(i % 3)]) * gcols[l * 3 * ns + i];
            direct_total += double(flux[l][int(i % 3)]) * dcols[l * 3 * ns + i];
        }
    report.gi_direct_ratio = direct_total > 0 ? gi_total / direct_total : 0.0;

    // The design: the lights kept, their dimming and watts, the schedule.
    std::vector<Light> kept;
    for (ScheduleRow& row : design.schedule) {
        row.count = 0;
        row.watts = 0;
    }
    const double old_watts = design.installed_watts;
    design.installed_watts = 0;
    for (size_t l : on) {
        Light light = design.lights[l];
        light.flux = flux[l];
        const double peak = std::max({double(flux[l].r), double(flux[l].g), double(flux[l].b)});
        light.dimming = upper[l] > 0 ? std::clamp(peak / upper[l], 0.0, 1.0) : 0.0;
        light.watts = watts[l] * light.dimming;
        design.installed_watts += light.watts;
        for (ScheduleRow& row : design.schedule)
            if (row.luminaire == light.luminaire) {
                row.count += 1;
                row.watts += light.watts;
            }
        kept.push_back(light);
    }
    design.lights = std::move(kept);
    if (old_watts > 0) design.watts_per_m2 *= design.installed_watts / old_watts;
    design.error = report.gi_error;
    report.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    design.timings.push_back({"gi stage", report.seconds});
    progress.report("gi stage", 1.0);
    return report;
}

}  // namespace ilp
