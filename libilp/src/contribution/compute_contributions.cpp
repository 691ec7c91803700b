// Filling the contribution matrix through an estimator, tile by tile: blocks bound the
// estimator's working memory and give the host progress and cancellation points.
#include <algorithm>
#include <cstdio>
#include <string>
#include <vector>

#include "ilp/candidates.hpp"
#include "ilp/column_source.hpp"
#include "ilp/contribution.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/progress.hpp"

namespace ilp {

std::vector<SensorPoint> sensor_points(const SensorSet& sensors) {
    std::vector<SensorPoint> points;
    points.reserve(sensors.size());
    for (const Sensor& s : sensors) points.push_back({s.position, s.normal});
    return points;
}

namespace {

// Gives the estimator the matrix's progress for the length of the computation, so that one long
// estimate() call can be cancelled inside (RadianceEstimator::set_progress), and takes it back
// on every way out.
class EstimatorProgressScope {
public:
    EstimatorProgressScope(const ColumnSource& source, const Progress& progress) : source_(source) {
        source_.set_progress(&progress);
    }
    ~EstimatorProgressScope() { source_.set_progress(nullptr); }
    EstimatorProgressScope(const EstimatorProgressScope&) = delete;
    EstimatorProgressScope& operator=(const EstimatorProgressScope&) = delete;

private:
    const ColumnSource& source_;
};

}  // namespace

static std::string gib(size_t bytes) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.3g GiB", static_cast<double>(bytes) / double(size_t(1) << 30));
    return buf;
}

ContributionMatrix compute_contributions(RadianceEstimator& estimator,
                                         const CandidateSet& candidates, const SensorSet& sensors,
                                         const ContributionOptions& options,
                                         const Progress& progress) {
    return compute_contributions(ColumnSource(estimator, sensors), candidates, options, progress);
}

ContributionMatrix compute_contributions(const ColumnSource& source, const CandidateSet& candidates,
                                         const ContributionOptions& options, const Progress& progress) {
    const size_t nl = candidates.size(), ns = source.sensor_count();
    if (options.block_lights == 0 || options.block_sensors == 0)
        throw Error("contribution options: block_lights and block_sensors must be > 0");
    const size_t bytes = contribution_memory_bytes(nl, ns, options.with_std_error);
    if (bytes > options.memory_budget_bytes)
        throw Error("the contribution matrix of " + std::to_string(nl) + " candidates x " +
                    std::to_string(ns) + " sensors needs " + gib(bytes) +
                    (options.with_std_error ? " (with standard errors)" : "") +
                    ", over the memory budget of " + gib(options.memory_budget_bytes) +
                    ": use fewer candidates (a larger cell size) or fewer sensors, or raise the "
                    "budget (memory_budget_bytes; ilp --memory-budget)");

    progress.report("contributions", 0.0);
    ContributionMatrix m(nl, ns, options.with_std_error);
    if (nl == 0 || ns == 0) {
        progress.report("contributions", 1.0);
        return m;
    }
    const EstimatorProgressScope progress_scope(source, progress);

    const size_t bl = std::min(options.block_lights, nl);
    const size_t bs = std::min(options.block_sensors, ns);
    const Vec3* lights = candidates.positions().data();
    // A block spanning every sensor has the matrix's own layout and is written in place.
    const bool in_place = bs == ns;
    std::vector<float> tile, tile_err;
    if (!in_place) {
        tile.resize(bl * bs * 3);
        if (options.with_std_error) tile_err.resize(tile.size());
    }
    const size_t light_blocks = (nl + bl - 1) / bl, sensor_blocks = (ns + bs - 1) / bs;
    const double total = static_cast<double>(light_blocks * sensor_blocks);
    size_t done = 0;
    for (size_t l0 = 0; l0 < nl; l0 += bl) {
        const size_t l1 = std::min(nl, l0 + bl);
        for (size_t s0 = 0; s0 < ns; s0 += bs) {
            const size_t s1 = std::min(ns, s0 + bs), w = s1 - s0;
            if (in_place) {
                source.columns(lights + l0, l1 - l0, 0, ns, m.column(l0),
                               options.with_std_error ? m.std_error_column(l0) : nullptr);
            } else {
                source.columns(lights + l0, l1 - l0, s0, s1, tile.data(),
                               options.with_std_error ? tile_err.data() : nullptr);
                for (size_t l = l0; l < l1; ++l) {
                    const float* src = tile.data() + (l - l0) * w * 3;
                    std::copy(src, src + w * 3, m.column(l) + 3 * s0);
                    if (options.with_std_error) {
                        const float* esrc = tile_err.data() + (l - l0) * w * 3;
                        std::copy(esrc, esrc + w * 3, m.std_error_column(l) + 3 * s0);
                    }
                }
            }
            ++done;
            progress.report("contributions", static_cast<double>(done) / total);
        }
    }
    return m;
}

}  // namespace ilp
