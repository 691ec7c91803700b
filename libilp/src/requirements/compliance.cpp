// Compliance of a design with a requirements goal at a sensor set (requirements.hpp).
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ilp/error.hpp"
#include "ilp/requirements.hpp"
#include "core/number_text.hpp"

namespace ilp {

namespace {

std::string lux_text(double v) {
    return ::ilp::core::printf_number("%.4g lx", v);
}

}  // namespace

Goal compliance_check_goal(const Goal& goal, size_t round) {
    Goal g = goal;
    g.seed = goal.seed + 1000003 * (round + 1);
    g.sensor_count = int(std::min<long long>(4LL * goal.sensor_count, Goal::kMaxSensors));
    for (GoalRegion& r : g.regions)
        if (r.sensors > 0) r.sensors = int(std::min<long long>(4LL * r.sensors, Goal::kMaxSensors));
    return g;
}

ComplianceReport check_compliance(const Goal& goal, const SensorSet& sensors, const std::vector<Rgb>& illuminance) {
    if (goal.kind != GoalKind::Requirements) throw Error("compliance: the goal is not a requirements goal");
    if (illuminance.size() != sensors.size())
        throw Error("compliance: " + std::to_string(illuminance.size()) + " illuminance values for " +
                    std::to_string(sensors.size()) + " sensors");
    ComplianceReport rep;
    rep.maintenance_factor = goal.maintenance_factor;
    rep.dark_level = goal.dark_level;
    rep.sensors = sensors.size();
    rep.regions.resize(goal.regions.size());
    std::vector<double> sum(goal.regions.size(), 0.0);
    for (size_t r = 0; r < goal.regions.size(); ++r) {
        rep.regions[r].name = goal.regions[r].name;
        if (goal.regions[r].requirement) rep.regions[r].required = *goal.regions[r].requirement;
        rep.regions[r].min = INFINITY;
    }
    for (size_t i = 0; i < sensors.size(); ++i) {
        if (sensors[i].region >= rep.regions.size()) continue;
        RegionCompliance& c = rep.regions[sensors[i].region];
        const double e = (double(illuminance[i].r) + illuminance[i].g + illuminance[i].b) / 3.0;
        ++c.sensors;
        sum[sensors[i].region] += e;
        c.min = std::min(c.min, e);
        c.max = std::max(c.max, e);
    }
    // A relative slack of 1e-6: the LP meets its bounds to its tolerance, not beyond.
    constexpr double kSlack = 1e-6;
    rep.compliant = true;
    for (size_t r = 0; r < rep.regions.size(); ++r) {
        RegionCompliance& c = rep.regions[r];
        if (c.sensors == 0) {
            c.min = 0;
            c.failure = "no sensors";
            c.compliant = false;
            rep.compliant = false;
            continue;
        }
        c.mean = sum[r] / double(c.sensors);
        c.maintained = goal.maintenance_factor * c.mean;
        c.uniformity = c.mean > 0 ? c.min / c.mean : 0.0;
        const Requirement& q = c.required;
        std::string why;
        auto add = [&](const std::string& s) { why += (why.empty() ? "" : "; ") + s; };
        if (q.dark) {
            if (c.max > goal.dark_level * (1 + kSlack))
                add("dark: brightest sensor " + lux_text(c.max) + " > " + lux_text(goal.dark_level));
        } else {
            if (c.maintained < q.maintained * (1 - kSlack))
                add("maintained " + lux_text(c.maintained) + " < Em " + lux_text(q.maintained));
            if (q.uniformity > 0 && c.uniformity < q.uniformity - kSlack) {
                char buf[64];
                std::snprintf(buf, sizeof buf, "U0 %.3f < %.3f", c.uniformity, q.uniformity);
                add(buf);
            }
            if (q.max && c.max > *q.max * (1 + kSlack)) add("max " + lux_text(c.max) + " > " + lux_text(*q.max));
        }
        c.failure = why;
        c.compliant = why.empty();
        rep.compliant = rep.compliant && c.compliant;
    }
    return rep;
}

}  // namespace ilp
