// A lighting configuration P: candidate lights with their presence factors (RGB flux), and the
// NNLS fit that gives the factors of any set of lights (paper Eq. 2 restricted to P).
#pragma once
#include <cstdint>
#include <limits>
#include <vector>

#include "solver/least_squares_system.hpp"

namespace ilp::solver {

struct LightConfiguration {
    std::vector<uint32_t> lights;   // candidate indices
    std::vector<Rgb3> a;            // presence factors, same order
    double error = std::numeric_limits<double>::infinity();  // relative L2 error, %
};

// Optimal presence factors of `lights` (NNLS per channel on the cached Gram matrix of the set),
// warm-started from `warm` (factors of a previous configuration, matched by candidate index).
LightConfiguration fit_configuration(LeastSquaresSystem& system, std::vector<uint32_t> lights,
                                     const LightConfiguration* warm = nullptr);

}  // namespace ilp::solver
