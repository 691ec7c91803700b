// The contribution matrix: irradiance of every unit-flux candidate at every sensor, per channel.
// Stored candidate-major (one contiguous 3·N_s column per candidate), float32.
#pragma once
#include "ilp/export.hpp"
#include <cstddef>
#include <cstdint>
#include <vector>

#include "ilp/math.hpp"
#include "ilp/estimator.hpp"
#include "ilp/progress.hpp"
#include "ilp/sensor.hpp"

namespace ilp {

class RadianceEstimator;
class CandidateSet;
class ColumnSource;

class ILP_API ContributionMatrix {
public:
    ContributionMatrix() = default;
    ContributionMatrix(size_t candidates, size_t sensors, bool with_std_error = false);

    size_t candidates() const { return candidates_; }
    size_t sensors() const { return sensors_; }
    size_t column_size() const { return 3 * sensors_; }   // floats per candidate

    // Column j: value (sensor i, channel c) at [3 * i + c].
    const float* column(size_t j) const { return data_.data() + j * column_size(); }
    float* column(size_t j) { return data_.data() + j * column_size(); }
    float at(size_t j, size_t i, int c) const { return data_[j * column_size() + 3 * i + c]; }

    bool has_std_error() const { return !std_error_.empty(); }
    const float* std_error_column(size_t j) const { return std_error_.data() + j * column_size(); }
    float* std_error_column(size_t j) { return std_error_.data() + j * column_size(); }

    size_t nonzeros() const;                       // entries > 0
    double sparsity() const;                       // fraction of zero entries
    size_t memory_bytes() const { return (data_.size() + std_error_.size()) * sizeof(float); }

private:
    size_t candidates_ = 0, sensors_ = 0;
    std::vector<float> data_;
    std::vector<float> std_error_;
};

struct ContributionOptions {
    size_t block_lights = 256;               // lights per estimator call
    size_t block_sensors = 4096;             // sensors per estimator call
    size_t memory_budget_bytes = size_t(8) << 30;  // refuse (with the estimate) beyond this
    bool with_std_error = false;
};

// Bytes a matrix of this size needs (to check before computing it).
ILP_API size_t contribution_memory_bytes(size_t candidates, size_t sensors, bool with_std_error);

ILP_API std::vector<SensorPoint> sensor_points(const SensorSet& sensors);

// Fills the matrix of the candidates at the source's sensors block by block, reporting progress
// and honouring cancellation between blocks (and inside the estimator's calls). Throws
// ilp::Error when the estimate exceeds the memory budget (the message gives the estimate and how
// to lower it).
ILP_API ContributionMatrix compute_contributions(const ColumnSource& source, const CandidateSet& candidates,
                                                 const ContributionOptions& options = {},
                                                 const Progress& progress = {});
// The same through a source made here for `sensors` (ColumnSource(estimator, sensors)).
ILP_API ContributionMatrix compute_contributions(RadianceEstimator& estimator,
                                         const CandidateSet& candidates, const SensorSet& sensors,
                                         const ContributionOptions& options = {},
                                         const Progress& progress = {});

}  // namespace ilp
