// The illuminance report: per region what was asked and what the design gives at the sensors.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/json_finite.hpp"

#include "ilp/error.hpp"
#include "ilp/contribution.hpp"
#include "ilp/estimator.hpp"
#include "ilp/report.hpp"
#include "render/renderer_impl.hpp"

namespace ilp {

std::vector<Rgb> sensor_irradiance(const SensorSet& sensors, const std::vector<Light>& lights,
                                   RadianceEstimator& estimator, const std::vector<Luminaire>& luminaires) {
    return ilp::render::irradiance_at(sensor_points(sensors), lights, estimator, {}, "report", luminaires);
}

IlluminanceReport make_illuminance_report(const Goal& goal, const SensorSet& sensors,
                                          const LightDesign& design, RadianceEstimator& estimator) {
    IlluminanceReport r = make_illuminance_report(goal, sensors, design,
                                                  sensor_irradiance(sensors, design.lights, estimator, goal.luminaires));
    if (r.estimator.empty()) r.estimator = estimator.info().name;
    return r;
}

IlluminanceReport make_illuminance_report(const Goal& goal, const SensorSet& sensors,
                                          const LightDesign& design, const std::vector<Rgb>& result) {
    if (result.size() != sensors.size())
        throw Error("illuminance report: " + std::to_string(result.size()) + " irradiance values for " +
                    std::to_string(sensors.size()) + " sensors");
    IlluminanceReport rep;
    rep.goal_unit = !design.goal_unit.empty() ? design.goal_unit : goal.unit;
    rep.flux_unit = !design.flux_unit.empty() ? design.flux_unit : flux_unit_for(rep.goal_unit);
    rep.estimator = design.estimator;
    rep.sensor_count = sensors.size();
    rep.lights = design.lights;
    rep.schedule = design.schedule;
    rep.installed_watts = design.installed_watts;
    rep.watts_per_m2 = design.watts_per_m2;
    for (const auto& l : design.lights) rep.total_flux += (double(l.flux.r) + l.flux.g + l.flux.b) / 3.0;

    size_t regions = goal.regions.size();
    for (const auto& s : sensors) regions = std::max(regions, size_t(s.region) + 1);
    struct Acc {
        size_t n = 0;
        double target = 0, sum = 0, lo = INFINITY, hi = -INFINITY, diff2 = 0, goal2 = 0;
    };
    std::vector<Acc> acc(regions);
    double diff2 = 0, goal2 = 0;
    for (size_t i = 0; i < sensors.size(); ++i) {
        Acc& a = acc[sensors[i].region];
        const Rgb t = sensors[i].target, e = result[i];
        const double mean_e = (double(e.r) + e.g + e.b) / 3.0;
        a.n++;
        a.target += (double(t.r) + t.g + t.b) / 3.0;
        a.sum += mean_e;
        a.lo = std::min(a.lo, mean_e);
        a.hi = std::max(a.hi, mean_e);
        for (int c = 0; c < 3; ++c) {
            const double d = double(e[c]) - double(t[c]);
            a.diff2 += d * d;
            a.goal2 += double(t[c]) * double(t[c]);
        }
    }
    for (size_t k = 0; k < regions; ++k) {
        const Acc& a = acc[k];
        diff2 += a.diff2;
        goal2 += a.goal2;
        if (a.n == 0) continue;
        RegionReport g;
        g.name = k < goal.regions.size() && !goal.regions[k].name.empty() ? goal.regions[k].name
                                                                          : "regions[" + std::to_string(k) + "]";
        g.sensors = a.n;
        g.target = a.target / double(a.n);
        g.mean = a.sum / double(a.n);
        g.min = a.lo;
        g.max = a.hi;
        g.uniformity = g.mean > 0 ? g.min / g.mean : 0.0;
        g.min_max_ratio = g.max > 0 ? g.min / g.max : 0.0;
        // A "keep dark" region has no relative error: report the absolute one as 100 % of nothing.
        g.error_percent = a.goal2 > 0 ? 100.0 * std::sqrt(a.diff2 / a.goal2) : (a.diff2 > 0 ? INFINITY : 0.0);
        g.mean_deviation_percent = g.target > 0 ? 100.0 * (g.mean - g.target) / g.target : 0.0;
        for (const RegionBound& b : design.regions)
            if (b.region == k) {
                g.bound_percent = b.bound_error;
                g.unreachable_percent = 100.0 * b.unreachable_fraction;
            }
        rep.regions.push_back(g);
    }
    rep.error_percent = goal2 > 0 ? 100.0 * std::sqrt(diff2 / goal2) : 0.0;
    rep.bound_percent = design.bound_error;
    if (goal.kind == GoalKind::Requirements) {
        rep.has_compliance = true;
        rep.compliance = check_compliance(goal, sensors, result);
    }
    return rep;
}

namespace {

// What rounds to 0.000 prints without a sign.
double no_minus_zero(double v) { return std::fabs(v) < 5e-4 ? 0.0 : v; }

std::string fmt(const char* f, double v) {
    char buf[64];
    std::snprintf(buf, sizeof buf, f, v);
    return buf;
}

std::string pad(const std::string& s, size_t w, bool right = true) {
    if (s.size() >= w) return s;
    return right ? std::string(w - s.size(), ' ') + s : s + std::string(w - s.size(), ' ');
}

double finite_or_null(double v) { return std::isfinite(v) ? v : -1.0; }

}  // namespace

std::string report_to_text(const IlluminanceReport& r) {
    std::string out;
    const std::string u = r.goal_unit;
    out += "Illuminance at the sensors (" + std::to_string(r.sensor_count) + " sensors, estimator " +
           (r.estimator.empty() ? std::string("?") : r.estimator) + ", values in " + u +
           ", channel mean)\n";
    if (!r.illumination.empty()) out += "Light counted: " + r.illumination + "\n";
    size_t nw = 6;
    for (const auto& g : r.regions) nw = std::max(nw, g.name.size());
    out += pad("region", nw, false) + pad("sensors", 9) + pad("target", 10) + pad("mean", 10) +
           pad("min", 10) + pad("max", 10) + pad("U0", 7) + pad("Ud", 7) + pad("mean dev", 10) +
           pad("error", 9) + pad("bound", 9) + pad("unreach.", 10) + "\n";
    for (const auto& g : r.regions) {
        out += pad(g.name, nw, false) + pad(std::to_string(g.sensors), 9) + pad(fmt("%.1f", g.target), 10) +
               pad(fmt("%.1f", g.mean), 10) + pad(fmt("%.1f", g.min), 10) + pad(fmt("%.1f", g.max), 10) +
               pad(fmt("%.2f", g.uniformity), 7) + pad(fmt("%.2f", g.min_max_ratio), 7) +
               pad(fmt("%+.1f %%", g.mean_deviation_percent), 10) +
               pad(std::isfinite(g.error_percent) ? fmt("%.1f %%", g.error_percent) : "n/a", 9) +
               pad(g.bound_percent >= 0 ? fmt("%.1f %%", g.bound_percent) : "n/a", 9) +
               pad(fmt("%.1f %%", g.unreachable_percent), 10) + "\n";
    }
    out += "relative L2 error over all sensors and channels: " + fmt("%.2f %%", r.error_percent);
    if (r.bound_percent >= 0) out += " (bound " + fmt("%.2f %%", r.bound_percent) + ")";
    out += "\n";
    out += "U0 = Emin / Emean, Ud = Emin / Emax; error = |E - Egoal|_2 / |Egoal|_2 over the region;\n"
           "bound = the error of NNLS over every admissible candidate (every light allowed): no design on\n"
           "this candidate grid does better; unreach. = share of the region's area that no admissible\n"
           "light reaches (inside closed objects; its sensors were drawn elsewhere)\n\n";
    out += "Lights (" + std::to_string(r.lights.size()) + ", total flux " + fmt("%.1f", r.total_flux) + " " +
           r.flux_unit + ")\n";
    out += pad("#", 4) + pad("x", 10) + pad("y", 10) + pad("z", 10) + pad("flux R", 11) + pad("flux G", 11) +
           pad("flux B", 11) + "\n";
    for (size_t i = 0; i < r.lights.size(); ++i) {
        const Light& l = r.lights[i];
        out += pad(std::to_string(i + 1), 4) + pad(fmt("%.3f", l.position.x), 10) +
               pad(fmt("%.3f", l.position.y), 10) + pad(fmt("%.3f", l.position.z), 10) +
               pad(fmt("%.1f", l.flux.r), 11) + pad(fmt("%.1f", l.flux.g), 11) + pad(fmt("%.1f", l.flux.b), 11) +
               "\n";
    }
    out += "flux in " + r.flux_unit + " per channel; positions in scene units\n";
    if (r.has_compliance) {
        const ComplianceReport& c = r.compliance;
        size_t w = 6;
        for (const auto& g : c.regions) w = std::max(w, g.name.size());
        out += "\nRequirements (maintenance factor " + fmt("%.2f", c.maintenance_factor) + ", at these " +
               std::to_string(c.sensors) + " sensors): " + (c.compliant ? "COMPLIANT" : "NOT COMPLIANT") + "\n";
        out += pad("region", w, false) + pad("Em req", 9) + pad("Em", 9) + pad("Emin", 9) + pad("U0 req", 8) +
               pad("U0", 7) + pad("max req", 9) + pad("max", 9) + pad("result", 8) + "\n";
        for (const auto& g : c.regions) {
            const Requirement& q = g.required;
            out += pad(g.name, w, false) +
                   pad(q.dark ? std::string("dark") : fmt("%.1f", q.maintained), 9) + pad(fmt("%.1f", g.maintained), 9) +
                   pad(fmt("%.1f", g.min), 9) + pad(q.uniformity > 0 ? fmt("%.2f", q.uniformity) : "-", 8) +
                   pad(fmt("%.2f", g.uniformity), 7) +
                   pad(q.dark ? fmt("%.1f", c.dark_level) : (q.max ? fmt("%.1f", *q.max) : "-"), 9) +
                   pad(fmt("%.1f", g.max), 9) + pad(g.compliant ? "pass" : "FAIL", 8) + "\n";
        }
        for (const auto& g : c.regions)
            if (!g.compliant) out += "  " + g.name + ": " + g.failure + "\n";
        out += "Em = maintenance factor x mean (new installation); Emin, U0 = Emin / mean and max are the new\n"
               "installation's; a dark region keeps every sensor at or below the dark level\n";
        for (size_t k = 0; k < r.isolux_plans.size() && k < c.regions.size(); ++k)
            if (!r.isolux_plans[k].empty()) out += "isolux plan of " + c.regions[k].name + ": " + r.isolux_plans[k] + "\n";
    }
    if (!r.schedule.empty()) {
        size_t lw = 9;
        for (const auto& s : r.schedule) lw = std::max(lw, s.luminaire.size() + 2);
        out += "\nLuminaire schedule\n";
        out += pad("luminaire", lw, false) + pad("count", 7) + pad("flux_max", 11) + pad("watts", 10) + "  photometry\n";
        size_t total = 0;
        for (const auto& s : r.schedule) {
            out += pad(s.luminaire, lw, false) + pad(std::to_string(s.count), 7) + pad(fmt("%.0f", s.flux_max), 11) +
                   pad(fmt("%.1f", s.watts), 10) + "  " + s.photometry + "\n";
            total += s.count;
        }
        out += pad("total", lw, false) + pad(std::to_string(total), 7) + pad("", 11) +
               pad(fmt("%.1f", r.installed_watts), 10) + "\n";
        out += "installed " + fmt("%.1f", r.installed_watts) + " W, " + fmt("%.2f", r.watts_per_m2) +
               " W/m^2 of the goal's area" +
               (r.installed_watts > 0 ? ", " + fmt("%.1f", r.total_flux / r.installed_watts) + " lm/W" : std::string()) +
               "; per light:\n";
        out += pad("#", 4) + "  " + pad("luminaire", lw, false) + pad("dimming", 9) + pad("watts", 9) +
               "  aim\n";
        for (size_t i = 0; i < r.lights.size(); ++i) {
            const Light& l = r.lights[i];
            if (l.luminaire.empty()) continue;
            out += pad(std::to_string(i + 1), 4) + "  " + pad(l.luminaire, lw, false) +
                   pad(fmt("%.1f %%", 100.0 * l.dimming), 9) + pad(fmt("%.2f", l.watts), 9) + "  (" +
                   fmt("%.3f", no_minus_zero(l.aim.x)) + ", " + fmt("%.3f", no_minus_zero(l.aim.y)) + ", " +
                   fmt("%.3f", no_minus_zero(l.aim.z)) + ")\n";
        }
    }
    return out;
}

std::string report_to_json(const IlluminanceReport& r) {
    nlohmann::ordered_json j;
    j["goal_unit"] = r.goal_unit;
    j["flux_unit"] = r.flux_unit;
    j["estimator"] = r.estimator;
    if (!r.illumination.empty()) j["illumination"] = r.illumination;
    j["sensor_count"] = r.sensor_count;
    j["error_percent"] = r.error_percent;
    if (r.bound_percent >= 0) j["bound_percent"] = r.bound_percent;
    else j["bound_percent"] = nullptr;
    j["total_flux"] = r.total_flux;
    j["value"] = "channel mean of the irradiance at the sensors";
    auto& regions = j["regions"] = nlohmann::ordered_json::array();
    for (const auto& g : r.regions) {
        nlohmann::ordered_json e;
        e["name"] = g.name;
        e["sensors"] = g.sensors;
        e["target"] = g.target;
        e["mean"] = g.mean;
        e["min"] = g.min;
        e["max"] = g.max;
        e["uniformity_u0"] = g.uniformity;
        e["min_max_ratio"] = g.min_max_ratio;
        e["mean_deviation_percent"] = g.mean_deviation_percent;
        // JSON has no infinity: a "keep dark" region that is lit has error -1 (undefined).
        e["error_percent"] = finite_or_null(g.error_percent);
        if (g.bound_percent >= 0) e["bound_percent"] = g.bound_percent;
        else e["bound_percent"] = nullptr;
        e["unreachable_percent"] = g.unreachable_percent;
        if (r.has_compliance)
            for (size_t ci = 0; ci < r.compliance.regions.size(); ++ci)
                if (const RegionCompliance& c = r.compliance.regions[ci]; c.name == g.name) {
                    nlohmann::ordered_json q;
                    if (c.required.dark) {
                        q["dark"] = true;
                        q["dark_level"] = r.compliance.dark_level;
                    } else {
                        q["maintained"] = c.required.maintained;
                        q["uniformity"] = c.required.uniformity;
                        if (c.required.max) q["max"] = *c.required.max;
                        else q["max"] = nullptr;
                    }
                    if (!c.required.activity.empty()) q["activity"] = c.required.activity;
                    e["required"] = q;
                    e["maintained"] = c.maintained;
                    e["compliant"] = c.compliant;
                    if (!c.compliant) e["failure"] = c.failure;
                    if (ci < r.isolux_plans.size() && !r.isolux_plans[ci].empty()) e["isolux_plan"] = r.isolux_plans[ci];
                }
        regions.push_back(e);
    }
    auto& lights = j["lights"] = nlohmann::ordered_json::array();
    for (const auto& l : r.lights) {
        nlohmann::ordered_json e = {{"position", {l.position.x, l.position.y, l.position.z}},
                                    {"flux", {l.flux.r, l.flux.g, l.flux.b}}};
        if (!l.luminaire.empty()) {
            e["luminaire"] = l.luminaire;
            e["aim"] = {l.aim.x, l.aim.y, l.aim.z};
            e["dimming"] = l.dimming;
            e["watts"] = l.watts;
        }
        lights.push_back(std::move(e));
    }
    if (!r.schedule.empty()) {
        auto& rows = j["schedule"] = nlohmann::ordered_json::array();
        for (const auto& s : r.schedule)
            rows.push_back({{"luminaire", s.luminaire},
                            {"photometry", s.photometry},
                            {"count", s.count},
                            {"flux_max", s.flux_max},
                            {"watts", s.watts}});
        j["installed_watts"] = r.installed_watts;
        j["watts_per_m2"] = r.watts_per_m2;
        if (r.installed_watts > 0) j["lm_per_w"] = r.total_flux / r.installed_watts;
    }
    if (r.has_compliance) {
        j["maintenance_factor"] = r.compliance.maintenance_factor;
        j["compliant"] = r.compliance.compliant;
    }
    ilp::core::require_finite_numbers(j, "report");
    return j.dump(2) + "\n";
}

}  // namespace ilp
