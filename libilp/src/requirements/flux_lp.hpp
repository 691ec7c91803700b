// The fluxes of a fixed set of lights that meet a requirements goal with the least power, as a
// linear program (solved by COIN-OR CLP's dual simplex). Per region r with sensors S_r and
// E_i = sum_j a_ij x_j (lx at sensor i, x_j the flux of light j):
//     mean_r(E)            >= mean_min_r                 (Em / MF: the maintained mean)
//     E_i - u_r mean_r(E)  >= 0      for i in S_r         (uniformity U0 >= u_r)
//     E_i                  <= max_r  for i in S_r         (a maximum, or a dark region's level)
//     lower_j <= x_j <= upper_j
// minimising sum_j cost_j x_j. No CLP type leaves this file pair.
#pragma once
#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

namespace ilp::requirements {

struct RegionLimits {
    std::vector<uint32_t> sensors;  // indices into the columns' sensor axis: the per-sensor rows
    std::vector<uint32_t> mean_sensors;  // the sensors the mean is taken over (empty: `sensors`)
    double mean_min = 0;            // 0: no mean requirement
    double uniformity = 0;          // 0: none
    double max = std::numeric_limits<double>::infinity();  // per sensor; infinity: none
};

struct FluxProblem {
    size_t sensors = 0;
    // columns[j][i]: lx at sensor i per unit flux of light j.
    std::vector<const float*> columns;
    std::vector<double> cost, lower, upper;  // per light; upper may be infinity
    std::vector<RegionLimits> regions;
};

struct FluxSolution {
    bool feasible = false;
    double objective = 0;      // sum cost_j x_j
    std::vector<double> flux;  // per light
    int status = -1;           // CLP's: 0 optimal, 1 primal infeasible, 2 unbounded, 3 stopped, 4 error
};

// Minimises the cost. An infeasible (or failed) program gives feasible = false.
FluxSolution solve_flux_lp(const FluxProblem& problem);

// The largest maintained-mean ratio region r can reach alone: max mean_r(E) subject to r's own
// uniformity and max rows and the flux bounds (infinity when the fluxes are unbounded and some
// light reaches r; 0 when none does).
double max_region_mean(const FluxProblem& problem, size_t r);

}  // namespace ilp::requirements
