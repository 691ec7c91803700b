// RadianceEstimator's default for set_progress(): an estimator that cannot be stopped inside a
// call is cancelled between calls, by its caller (compute_contributions polls between tiles).
#include "ilp/estimator.hpp"

namespace ilp {

void RadianceEstimator::set_progress(const Progress*) {}

}  // namespace ilp
