// The interreflection stage of a requirements solve (requirement_search.hpp): the direct-light
// design's lights traced with the GI estimator, their fluxes re-solved by the flux LP on the
// interreflected columns (interreflection adds light, so the power drops), lights dropped by the
// same elimination, and compliance judged with the GI estimator at fresh check sensors.
#include <algorithm>
#include <numeric>

#include "core/number_text.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "requirements/requirement_search.hpp"

namespace ilp::requirements {

std::vector<PlacedLight> gi_resolve(const Goal& goal, const CandidatePool& pool, const std::vector<PlacedLight>& chosen,
                                    const SensorSet& sensors, const SensorSet& search_sensors_in,
                                    const CheckSampler& check_sampler, size_t first_round, RadianceEstimator& gi,
                                    const RequirementOptions& options, RequirementDesign& out, CandidatePool& gi_pool,
                                    const std::vector<size_t>& reserve_in) {
    out.gi = true;
    // The sub-pool: the chosen lights only (their kinds, positions); columns traced below.
    gi_pool = CandidatePool{};
    gi_pool.kinds = pool.kinds;
    gi_pool.watts_known = pool.watts_known;
    gi_pool.profiles = pool.profiles;
    for (const PlacedLight& l : chosen) {
        gi_pool.kind.push_back(pool.kind[l.index]);
        gi_pool.candidate.push_back(pool.candidate[l.index]);
        gi_pool.position.push_back(pool.position[l.index]);
    }
    std::vector<size_t> origin;  // per gi_pool light, its index in `pool`
    for (const PlacedLight& l : chosen) origin.push_back(l.index);
    std::vector<size_t> all(gi_pool.size());
    std::iota(all.begin(), all.end(), size_t(0));
    std::vector<size_t> reserve;  // not yet in gi_pool
    for (size_t j : reserve_in)
        if (std::find(origin.begin(), origin.end(), j) == origin.end()) reserve.push_back(j);
    std::vector<size_t> max_count;
    for (const LightKind& k : pool.kinds) max_count.push_back(k.max_count);

    SensorSet search_sensors = search_sensors_in;
    std::vector<Tightening> tight(goal.regions.size());
    std::vector<PlacedLight> best;
    bool have = false;
    const size_t rounds = std::max<size_t>(1, options.compliance_rounds + 1);
    auto judge = [&](const std::vector<PlacedLight>& placed, size_t round) {
        const SensorSet check = check_sampler(first_round + round);
        if (check.empty()) throw Error("solve_requirements: the check sensor set is empty");
        const std::vector<Rgb> at_check = check_illuminance(gi_pool, placed, check, gi);
        std::vector<Rgb> at_search = pool_illuminance(gi_pool, placed);
        at_search.resize(sensors.size());  // the goal's own sensors come first
        out.search = check_compliance(goal, sensors, at_search);
        out.check = check_compliance(goal, check, at_check);
        return std::make_pair(check, at_check);
    };
    for (size_t round = 0; round < rounds; ++round) {
        gi_pool.lux = light_columns(gi_pool, all, search_sensors, gi);
        gi_pool.sensors = search_sensors.size();
        const std::vector<RegionLimits> limits = region_limits(goal, search_sensors, tight);
        SearchResult s = search(gi_pool, limits, options, max_count);
        const std::string tag = "gi round " + std::to_string(round + 1) + ": ";
        // The LP at these positions cannot meet the (tightened) requirements with interreflection:
        // more candidates, traced with the GI estimator, and the search again over them all.
        for (int stage = 0; !s.feasible && options.gi_add_candidates && stage < 3; ++stage) {
            std::vector<size_t> add;
            if (stage == 0) {
                add = reserve;
                reserve.clear();
            }
            const bool from_reserve = !add.empty();
            if (add.empty()) {
                // The regions failing (the last GI check, or before any the fluxes at hand on the
                // interreflected columns at the goal's sensors), and per region the candidates
                // brightest, on direct light, at its darkest quarter of search sensors under GI.
                std::vector<PlacedLight> at;
                if (have) at = best;
                else
                    for (size_t k = 0; k < chosen.size(); ++k) at.push_back({k, chosen[k].flux});
                const std::vector<Rgb> e = pool_illuminance(gi_pool, at);
                ComplianceReport failing = out.check;
                if (!have || failing.regions.empty()) {
                    std::vector<Rgb> goal_e(e.begin(), e.begin() + std::ptrdiff_t(sensors.size()));
                    failing = check_compliance(goal, sensors, goal_e);
                }
                const size_t ps = std::min(pool.sensors, gi_pool.sensors);
                for (size_t r = 0; r < failing.regions.size(); ++r) {
                    if (failing.regions[r].compliant || !goal.regions[r].requirement || goal.regions[r].requirement->dark)
                        continue;
                    std::vector<std::pair<float, uint32_t>> dark;
                    for (size_t i = 0; i < ps; ++i)
                        if (search_sensors[i].region == r) dark.emplace_back(e[i].r, uint32_t(i));
                    std::sort(dark.begin(), dark.end());
                    dark.resize((dark.size() + 3) / 4);
                    std::vector<std::pair<double, size_t>> rank;
                    for (size_t j = 0; j < pool.size(); ++j) {
                        if (std::find(origin.begin(), origin.end(), j) != origin.end()) continue;
                        const LightKind& kind = pool.kinds[pool.kind[j]];
                        double v = 0;
                        for (const auto& d : dark) v += double(pool.column(j)[d.second]);
                        // Per watt (per lumen without watts): the cheapest light where it is missing.
                        if (v > 0) rank.emplace_back(-v / kind.cost_per_flux, j);
                    }
                    std::sort(rank.begin(), rank.end());
                    for (size_t k = 0; k < std::min<size_t>(8, rank.size()); ++k) add.push_back(rank[k].second);
                }
                std::sort(add.begin(), add.end());
                add.erase(std::unique(add.begin(), add.end()), add.end());
            }
            if (add.empty()) break;
            CandidatePool extra;
            extra.kinds = pool.kinds;
            for (size_t j : add) {
                extra.kind.push_back(pool.kind[j]);
                extra.candidate.push_back(pool.candidate[j]);
                extra.position.push_back(pool.position[j]);
            }
            std::vector<size_t> ex(add.size());
            std::iota(ex.begin(), ex.end(), size_t(0));
            const std::vector<float> cols = light_columns(extra, ex, search_sensors, gi);
            for (size_t k = 0; k < add.size(); ++k) {
                gi_pool.kind.push_back(pool.kind[add[k]]);
                gi_pool.candidate.push_back(pool.candidate[add[k]]);
                gi_pool.position.push_back(pool.position[add[k]]);
                origin.push_back(add[k]);
                all.push_back(all.size());
            }
            gi_pool.lux.insert(gi_pool.lux.end(), cols.begin(), cols.end());
            out.gi_added += add.size();
            s = search(gi_pool, limits, options, max_count);
            out.notes.push_back(tag + "the LP at the design's positions cannot meet the requirements with "
                                      "interreflection: " + std::to_string(add.size()) + " more candidates (" +
                                (from_reserve ? std::string("the direct search's other lit candidates")
                                     : std::string("brightest where a failing region is darkest")) +
                                ") traced with GI, " + (s.feasible ? "met" : "still not met"));
        }
        if (!s.feasible) {
            if (have) {
                out.notes.push_back(tag + "the tightened LP on the interreflected columns is infeasible; the previous "
                                          "round's design is kept");
                break;
            }
            // The GI estimate of a binding row can fall below the direct one by its noise: the
            // direct-light fluxes are kept and judged with interreflection.
            for (size_t k = 0; k < chosen.size(); ++k) best.push_back({k, chosen[k].flux});
            have = true;
            out.gi_rounds = round + 1;
            judge(best, round);
            out.notes.push_back(tag + "the LP on the interreflected columns of the direct design's lights is "
                                      "infeasible; its direct-light fluxes are kept and judged with interreflection");
            break;
        }
        std::vector<PlacedLight> placed;
        for (size_t k = 0; k < s.lights.size(); ++k) placed.push_back({s.lights[k], s.flux[k]});
        best = placed;
        have = true;
        out.gi_rounds = round + 1;
        const auto [check, at_check] = judge(placed, round);
        size_t kept = 0;
        for (const PlacedLight& l : placed) kept += l.index < chosen.size();
        out.notes.push_back(tag + std::to_string(kept) + " of the direct design's " + std::to_string(chosen.size()) +
                            " lights" + (placed.size() > kept ? " + " + std::to_string(placed.size() - kept) + " added" : "") +
                            ", " +
                            ::ilp::core::printf_number("%.1f", pool_power(gi_pool, placed)) +
                            (pool.watts_known ? " W" : " lm") + " on interreflected light");
        if (out.check.compliant || round + 1 == rounds) break;
        const size_t added =
            tighten_after_check(goal, check, at_check, out.check, options.tighten_margin, tight, search_sensors);
        out.notes.push_back(tag + "not compliant with interreflection at " + std::to_string(check.size()) +
                            " check sensors; " + std::to_string(added) + " of them join the search");
    }
    out.power = pool_power(gi_pool, best);
    return best;
}

}  // namespace ilp::requirements
