// P_initial (paper §3.3): NNLS over every candidate; presence factors near zero mean "no light
// here" and are dropped.
#pragma once
#include "ilp/progress.hpp"
#include "solver/light_configuration.hpp"
#include "solver/nnls.hpp"

namespace ilp::solver {

// Keeps candidates whose largest channel exceeds threshold * the largest factor overall, and
// re-fits them (dropping the tail changes the optimum slightly).
// `full`, when given, receives the NNLS optimum over every candidate before the threshold (the
// bound no design on this grid beats).
LightConfiguration initial_configuration(LeastSquaresSystem& system, double threshold,
                                         NnlsReport* report = nullptr, const Progress& progress = {},
                                         SparseSolution* full = nullptr);

// Grows a configuration by best complements of its positive residual until it has `count`
// lights (for exact_lights beyond |P_initial|).
LightConfiguration grow_configuration(LeastSquaresSystem& system, const class ComplementSearch& search,
                                      LightConfiguration config, size_t count);

}  // namespace ilp::solver
