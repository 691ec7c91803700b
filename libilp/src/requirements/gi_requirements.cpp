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
                                    const RequirementOptions& options, RequirementDesign& out, CandidatePool& gi_pool) {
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
    std::vector<size_t> all(gi_pool.size());
    std::iota(all.begin(), all.end(), size_t(0));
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
        const SearchResult s = search(gi_pool, limits, options, max_count);
        const std::string tag = "gi round " + std::to_string(round + 1) + ": ";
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
        out.notes.push_back(tag + std::to_string(placed.size()) + " of the direct design's " +
                            std::to_string(chosen.size()) + " lights, " +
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
