// The lumen-method baseline (requirement_search.hpp): what forward tools auto-place. Per lit
// region a regular grid over the region's footprint (its sensors' extent across the scene's up),
// each grid point snapped to the nearest admissible position of the goal's first luminaire type,
// every light at full output. N comes from the lumen method, N = Em * A / (Phi * UF * MF), with
// the utilisation measured: Phi * UF / A is the region's mean illuminance per light of a first
// 2 x 2 grid, through the estimator (the GI estimator's, interreflection included, when given). A region still failing at the check sensors gets a grid of
// ceil(1.15 N) (at least N + 1) and all are evaluated again, until every region complies.
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/number_text.hpp"
#include "ilp/error.hpp"
#include "requirements/requirement_search.hpp"

namespace ilp::requirements {

namespace {

struct Footprint {
    double u0 = std::numeric_limits<double>::infinity(), u1 = -std::numeric_limits<double>::infinity();
    double v0 = std::numeric_limits<double>::infinity(), v1 = -std::numeric_limits<double>::infinity();
};

// Grid of about n points over the footprint, snapped to the nearest of `choices` (pool indices);
// duplicates removed.
std::vector<size_t> grid_over(const Footprint& f, size_t n, const std::vector<size_t>& choices,
                              const CandidatePool& pool, Vec3 eu, Vec3 ev) {
    const double lu = std::max(1e-6, f.u1 - f.u0), lv = std::max(1e-6, f.v1 - f.v0);
    const size_t cols = std::max<size_t>(1, size_t(std::lround(std::sqrt(double(n) * lu / lv))));
    const size_t rows = std::max<size_t>(1, (n + cols - 1) / cols);
    std::vector<size_t> out;
    for (size_t r = 0; r < rows; ++r)
        for (size_t c = 0; c < cols; ++c) {
            const double u = f.u0 + (double(c) + 0.5) / double(cols) * lu;
            const double v = f.v0 + (double(r) + 0.5) / double(rows) * lv;
            size_t best = choices.front();
            double best_d = std::numeric_limits<double>::infinity();
            for (size_t j : choices) {
                const Vec3 p = pool.position[j];
                const double du = double(dot(p, eu)) - u, dv = double(dot(p, ev)) - v;
                const double d = du * du + dv * dv;
                if (d < best_d) {
                    best_d = d;
                    best = j;
                }
            }
            if (std::find(out.begin(), out.end(), best) == out.end()) out.push_back(best);
        }
    return out;
}

}  // namespace

std::vector<PlacedLight> lumen_grid(const Goal& goal, const CandidatePool& pool, const SensorSet& sensors,
                                    const SensorSet& check_sensors, RadianceEstimator& estimator, size_t max_rounds,
                                    std::vector<std::string>& notes, size_t& rounds) {
    if (pool.kinds.empty() || pool.kinds[0].luminaire < 0)
        throw Error("--method lumen-grid needs luminaires in the goal (a rated flux per light)");
    const LightKind& kind = pool.kinds[0];
    // Horizontal axes across up (the scene's up is the normal of the footprint plane).
    Vec3 up{0, 0, 1};
    if (!pool.sets.empty()) {
        // The first kind's aim is down for a ceiling grid; up is its opposite.
        const Vec3 a = kind.aim;
        if (length(a) > 0) up = a * -1.0f;
    }
    Vec3 eu = std::fabs(up.x) < 0.9f ? Vec3{1, 0, 0} : Vec3{0, 1, 0};
    eu = normalize(eu - up * dot(eu, up));
    const Vec3 ev = cross(up, eu);
    std::vector<size_t> of_kind;
    for (size_t j = 0; j < pool.size(); ++j)
        if (pool.kind[j] == 0) of_kind.push_back(j);
    if (of_kind.empty()) throw Error("--method lumen-grid: luminaire '" + kind.name + "' has no admissible position");

    const size_t nr = goal.regions.size();
    std::vector<Footprint> foot(nr);
    std::vector<size_t> count(nr, 0);
    std::vector<std::vector<size_t>> choices(nr);
    for (const Sensor& s : sensors) {
        if (s.region >= nr) continue;
        Footprint& f = foot[s.region];
        const double u = dot(s.position, eu), v = dot(s.position, ev);
        f.u0 = std::min(f.u0, u);
        f.u1 = std::max(f.u1, u);
        f.v0 = std::min(f.v0, v);
        f.v1 = std::max(f.v1, v);
    }
    std::vector<char> lit(nr, 0);
    for (size_t r = 0; r < nr; ++r) {
        const auto& q = goal.regions[r].requirement;
        lit[r] = q && !q->dark && q->maintained > 0 && std::isfinite(foot[r].u0);
        if (!lit[r]) continue;
        for (size_t j : of_kind) {  // the positions above the footprint, else all of them
            const double u = dot(pool.position[j], eu), v = dot(pool.position[j], ev);
            if (u >= foot[r].u0 && u <= foot[r].u1 && v >= foot[r].v0 && v <= foot[r].v1) choices[r].push_back(j);
        }
        if (choices[r].empty()) choices[r] = of_kind;
    }
    std::vector<PlacedLight> placed;
    auto assemble = [&]() {
        std::vector<size_t> all;
        for (size_t r = 0; r < nr; ++r) {
            if (!lit[r]) continue;
            for (size_t j : grid_over(foot[r], count[r], choices[r], pool, eu, ev))
                if (std::find(all.begin(), all.end(), j) == all.end()) all.push_back(j);
        }
        std::vector<PlacedLight> out;
        for (size_t j : all) out.push_back({j, kind.flux_max});
        return out;
    };
    // N per region from the lumen method, the utilisation measured on a 2 x 2 grid (that region's alone).
    for (size_t r = 0; r < nr; ++r) {
        if (!lit[r]) continue;
        const std::vector<size_t> trial = grid_over(foot[r], 4, choices[r], pool, eu, ev);
        std::vector<PlacedLight> t;
        for (size_t j : trial) t.push_back({j, kind.flux_max});
        const std::vector<Rgb> e = check_illuminance(pool, t, sensors, estimator);
        double sum = 0;
        size_t n = 0;
        for (size_t i = 0; i < sensors.size(); ++i)
            if (sensors[i].region == r) {
                sum += e[i].r;
                ++n;
            }
        const double per_light = n && !trial.empty() ? sum / double(n) / double(trial.size()) : 0.0;
        const double need = goal.regions[r].requirement->maintained / goal.maintenance_factor;
        count[r] = per_light > 0 ? size_t(std::ceil(need / per_light)) : 1;
        count[r] = std::clamp<size_t>(count[r], 1, choices[r].size());
    }
    const size_t limit = std::max<size_t>(max_rounds, 24);
    rounds = 0;
    // A region that meets its mean and max but not its U0, and whose U0 did not rise (by 1 %)
    // over two growths in a row, stops growing and goes back to the count of its best U0: more
    // lights of the same grid do not fix a shadow (a designer would not add them either).
    std::vector<double> best_u0(nr, -1.0);
    std::vector<size_t> best_count(nr, 0), strikes(nr, 0);
    std::vector<char> stalled(nr, 0);
    bool reverted = false;
    for (size_t round = 0; round < limit; ++round) {
        placed = assemble();
        rounds = round + 1;
        const ComplianceReport c = check_compliance(goal, check_sensors, check_illuminance(pool, placed, check_sensors, estimator));
        bool grown = false;
        for (size_t r = 0; r < nr; ++r) {
            if (!lit[r] || c.regions[r].compliant || stalled[r]) continue;
            const RegionCompliance& g = c.regions[r];
            const Requirement& q = *goal.regions[r].requirement;
            const bool only_u0 = g.maintained >= q.maintained * (1 - 1e-9) && (!q.max || g.max <= *q.max);
            if (!only_u0) {
                strikes[r] = 0;
            } else if (best_u0[r] < 0 || g.uniformity > best_u0[r] * 1.01 + 1e-12) {
                best_u0[r] = g.uniformity;
                best_count[r] = count[r];
                strikes[r] = 0;
            } else if (++strikes[r] >= 2) {
                stalled[r] = 1;
                count[r] = best_count[r];
                reverted = true;
                notes.push_back("lumen grid: '" + goal.regions[r].name + "' U0 " +
                                ::ilp::core::printf_number("%.3f", g.uniformity) +
                                " did not rise with more lights (best " + ::ilp::core::printf_number("%.3f", best_u0[r]) +
                                "); its grid goes back to " + std::to_string(count[r]));
                continue;
            }
            const size_t next = std::min(choices[r].size(), std::max(count[r] + 1, size_t(std::ceil(1.15 * double(count[r])))));
            if (next > count[r]) {
                count[r] = next;
                grown = true;
            }
        }
        if (c.compliant || !grown) break;
    }
    if (reverted) placed = assemble();
    notes.push_back("lumen grid: " + std::to_string(placed.size()) + " '" + kind.name + "' at full output after " +
                    std::to_string(rounds) + " round(s)");
    return placed;
}

}  // namespace ilp::requirements
