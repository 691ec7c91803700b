// The candidate pool of a requirements solve, and designs made from it (requirement_search.hpp).
#include <algorithm>
#include <cmath>

#include "ilp/error.hpp"
#include "ilp/column_source.hpp"
#include "ilp/estimator.hpp"
#include "ilp/luminaire.hpp"
#include "ilp/scene.hpp"
#include "requirements/requirement_search.hpp"

namespace ilp::requirements {

CandidatePool build_pool(const Scene& scene, const Goal& goal, const SensorSet& sensors,
                         const CandidateOptions& placement, RadianceEstimator& estimator,
                         const ContributionOptions& contribution, const Progress& progress) {
    CandidatePool pool;
    if (goal.luminaires.empty()) {
        LightKind k;
        k.name = "isotropic";
        pool.kinds.push_back(k);
        pool.sets.push_back(CandidateSet::build_admissible(scene, sensors, placement, placement.target_count));
    } else {
        pool.profiles = std::make_shared<const std::vector<EmissionProfile>>(luminaire_profiles(goal.luminaires));
        pool.watts_known = true;
        for (const Luminaire& l : goal.luminaires) pool.watts_known = pool.watts_known && l.watts > 0;
        for (size_t t = 0; t < goal.luminaires.size(); ++t) {
            const Luminaire& l = goal.luminaires[t];
            LightKind k;
            k.name = l.name;
            k.luminaire = int(t);
            k.flux_max = l.flux_max;
            k.flux_min = l.flux_min;
            k.watts = l.watts;
            k.cost_per_flux = pool.watts_known ? l.watts / l.flux_max : 1.0;
            k.max_count = l.max_count;
            if (l.aim == AimRule::Free)
                throw Error("luminaire '" + l.name + "': \"aim\": \"free\" is not supported by requirement goals yet "
                            "(a ground_truth, regions or painted goal aims free lights); give \"down\" or a fixed [x,y,z]");
            k.aim = luminaire_aim(l, scene.up());
            pool.kinds.push_back(k);
            CandidateOptions o = placement;
            if (l.mount) {
                o.mounting = l.mount;
                o.mounting_offset = l.mount_offset;
                o.near_geometry = 0;
            }
            try {
                pool.sets.push_back(CandidateSet::build(scene, sensors, o));
            } catch (const Error& e) {
                throw Error("luminaire '" + l.name + "': " + e.what());
            }
        }
    }
    pool_columns(pool, sensors, estimator, contribution, progress);
    if (pool.size() == 0) throw Error("requirements: no admissible light position (check the placement / mounts)");
    return pool;
}

void pool_columns(CandidatePool& pool, const SensorSet& sensors, RadianceEstimator& estimator,
                  const ContributionOptions& contribution, const Progress& progress) {
    const size_t ns = sensors.size();
    pool.sensors = ns;
    pool.kind.clear();
    pool.candidate.clear();
    pool.position.clear();
    pool.lux.clear();
    size_t total = 0;
    for (const CandidateSet& s : pool.sets) total += s.size();
    pool.lux.reserve(total * ns);
    ColumnSource source(estimator, sensors);
    if (pool.profiles) source = source.with_profiles(pool.profiles);
    for (size_t t = 0; t < pool.kinds.size(); ++t) {
        const LightKind& kind = pool.kinds[t];
        const ColumnSource typed =
            kind.luminaire < 0 ? source : source.with_emission(aimed_emission(uint32_t(kind.luminaire), kind.aim));
        const ContributionMatrix m = compute_contributions(typed, pool.sets[t], contribution, progress);
        for (size_t j = 0; j < pool.sets[t].size(); ++j) {
            pool.kind.push_back(uint32_t(t));
            pool.candidate.push_back(int64_t(j));
            pool.position.push_back(pool.sets[t].positions()[j]);
            const float* c = m.column(j);
            for (size_t i = 0; i < ns; ++i) pool.lux.push_back((c[3 * i] + c[3 * i + 1] + c[3 * i + 2]) / 3.0f);
        }
    }
}

std::vector<Rgb> pool_illuminance(const CandidatePool& pool, const std::vector<PlacedLight>& lights) {
    std::vector<double> e(pool.sensors, 0.0);
    for (const PlacedLight& l : lights) {
        const float* c = pool.column(l.index);
        for (size_t i = 0; i < pool.sensors; ++i) e[i] += l.flux * double(c[i]);
    }
    std::vector<Rgb> out(pool.sensors);
    for (size_t i = 0; i < pool.sensors; ++i) out[i] = Rgb(float(e[i]));
    return out;
}

std::vector<float> light_columns(const CandidatePool& pool, const std::vector<size_t>& lights, const SensorSet& sensors,
                                 RadianceEstimator& estimator) {
    const size_t ns = sensors.size();
    ColumnSource source(estimator, sensors);
    if (pool.profiles) source = source.with_profiles(pool.profiles);
    std::vector<float> out(lights.size() * ns, 0.0f);
    // Batches of lights in one estimate call: an estimator that traces paths per sensor (the
    // path tracer) shares them between the lights of a call.
    constexpr size_t kBatch = 64;
    std::vector<float> block;
    std::vector<Vec3> pos;
    std::vector<LightEmission> em;
    for (size_t b = 0; b < lights.size(); b += kBatch) {
        const size_t n = std::min(kBatch, lights.size() - b);
        pos.clear();
        em.clear();
        bool profiled = false;
        for (size_t k = 0; k < n; ++k) {
            const LightKind& kind = pool.kinds[pool.kind[lights[b + k]]];
            pos.push_back(pool.position[lights[b + k]]);
            if (kind.luminaire >= 0) {
                profiled = true;
                em.push_back(aimed_emission(uint32_t(kind.luminaire), kind.aim));
            } else {
                em.push_back(LightEmission{});
            }
        }
        block.assign(n * 3 * ns, 0.0f);
        if (ns > 0) {
            if (profiled) source.emission_columns(pos.data(), em.data(), n, 0, ns, block.data());
            else source.columns(pos.data(), n, block.data());
        }
        for (size_t k = 0; k < n; ++k)
            for (size_t i = 0; i < ns; ++i) {
                const float* c = &block[(k * ns + i) * 3];
                out[(b + k) * ns + i] = (c[0] + c[1] + c[2]) / 3.0f;
            }
    }
    return out;
}

std::vector<Rgb> check_illuminance(const CandidatePool& pool, const std::vector<PlacedLight>& lights,
                                   const SensorSet& sensors, RadianceEstimator& estimator) {
    const size_t ns = sensors.size();
    std::vector<size_t> index;
    for (const PlacedLight& l : lights) index.push_back(l.index);
    const std::vector<float> cols = light_columns(pool, index, sensors, estimator);
    std::vector<double> e(ns, 0.0);
    for (size_t k = 0; k < lights.size(); ++k)
        for (size_t i = 0; i < ns; ++i) e[i] += lights[k].flux * double(cols[k * ns + i]);
    std::vector<Rgb> out(ns);
    for (size_t i = 0; i < ns; ++i) out[i] = Rgb(float(e[i]));
    return out;
}

CandidatePool subpool(const CandidatePool& pool, const std::vector<size_t>& lights) {
    CandidatePool sub;
    sub.kinds = pool.kinds;
    sub.watts_known = pool.watts_known;
    sub.sensors = pool.sensors;
    sub.lux.reserve(lights.size() * pool.sensors);
    for (size_t j : lights) {
        sub.kind.push_back(pool.kind[j]);
        sub.candidate.push_back(pool.candidate[j]);
        sub.position.push_back(pool.position[j]);
        sub.lux.insert(sub.lux.end(), pool.column(j), pool.column(j) + pool.sensors);
    }
    return sub;
}

double pool_power(const CandidatePool& pool, const std::vector<PlacedLight>& lights) {
    double p = 0;
    for (const PlacedLight& l : lights) {
        const LightKind& k = pool.kinds[pool.kind[l.index]];
        p += pool.watts_known ? k.watts * l.flux / k.flux_max : l.flux;
    }
    return p;
}

LightDesign pool_design(const Goal& goal, const CandidatePool& pool, const std::vector<PlacedLight>& lights) {
    LightDesign d;
    d.goal_unit = goal.unit;
    d.flux_unit = flux_unit_for(goal.unit);
    if (!goal.luminaires.empty())
        for (const Luminaire& l : goal.luminaires) {
            ScheduleRow row;
            row.luminaire = l.name;
            row.photometry = l.photometry_path;
            row.flux_max = l.flux_max;
            d.schedule.push_back(row);
        }
    for (const PlacedLight& l : lights) {
        const LightKind& k = pool.kinds[pool.kind[l.index]];
        Light out(pool.position[l.index], Rgb(float(l.flux)), pool.candidate[l.index]);
        if (k.luminaire >= 0) {
            out.luminaire = k.name;
            out.aim = k.aim;
            out.dimming = std::clamp(l.flux / k.flux_max, 0.0, 1.0);
            out.watts = k.watts * out.dimming;
            d.installed_watts += out.watts;
            d.schedule[size_t(k.luminaire)].count += 1;
            d.schedule[size_t(k.luminaire)].watts += out.watts;
        }
        d.lights.push_back(out);
    }
    return d;
}

}  // namespace ilp::requirements
