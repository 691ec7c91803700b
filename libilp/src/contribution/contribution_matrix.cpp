#include <cstddef>
#include <limits>

#include "ilp/contribution.hpp"
#include "ilp/error.hpp"

namespace ilp {

size_t contribution_memory_bytes(size_t candidates, size_t sensors, bool with_std_error) {
    // Saturate instead of wrapping, so an absurd request is refused rather than allocated small.
    const size_t max = std::numeric_limits<size_t>::max();
    const size_t per_candidate_floats = 3 * sensors;
    if (sensors > max / 3) return max;
    const size_t copies = with_std_error ? 2 : 1;
    const size_t bytes_per_candidate = per_candidate_floats * sizeof(float) * copies;
    if (per_candidate_floats != 0 && bytes_per_candidate / per_candidate_floats != sizeof(float) * copies)
        return max;
    if (bytes_per_candidate != 0 && candidates > max / bytes_per_candidate) return max;
    return candidates * bytes_per_candidate;
}

ContributionMatrix::ContributionMatrix(size_t candidates, size_t sensors, bool with_std_error)
    : candidates_(candidates), sensors_(sensors) {
    if (contribution_memory_bytes(candidates, sensors, with_std_error) ==
        std::numeric_limits<size_t>::max())
        throw Error("contribution matrix of " + std::to_string(candidates) + " candidates x " +
                    std::to_string(sensors) + " sensors does not fit in memory");
    data_.assign(candidates * 3 * sensors, 0.0f);
    if (with_std_error) std_error_.assign(candidates * 3 * sensors, 0.0f);
}

size_t ContributionMatrix::nonzeros() const {
    size_t n = 0;
    for (float v : data_) n += v > 0.0f;
    return n;
}

double ContributionMatrix::sparsity() const {
    if (data_.empty()) return 0.0;
    return 1.0 - static_cast<double>(nonzeros()) / static_cast<double>(data_.size());
}

}  // namespace ilp
