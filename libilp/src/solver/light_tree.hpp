// The light tree (paper §3.4, Algorithm 1), built bottom-up from P_initial: repeatedly merge the
// two lights whose actual contributions a_s c_s, a_t c_t are most alike, and replace them by the
// candidate that best complements what the remaining lights leave missing. Every level is a
// cut; level k holds the configuration with (about) k lights.
#pragma once
#include <vector>

#include "ilp/progress.hpp"
#include "solver/complement_search.hpp"
#include "solver/light_configuration.hpp"

namespace ilp::solver {

// Levels ordered by light count ascending; the last one is `initial` itself (re-fitted).
std::vector<LightConfiguration> build_light_tree(LeastSquaresSystem& system,
                                                 const ComplementSearch& search,
                                                 const LightConfiguration& initial,
                                                 const Progress& progress = {});

}  // namespace ilp::solver
