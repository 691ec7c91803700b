// One light's Nelder-Mead (3-D, or 2-D on a mount), shared by the coverage refinement (refine.cpp) and the HLD
// baseline (baselines/hld.cpp), so the two methods differ only in their objectives.
#pragma once
#include <cstddef>
#include <functional>

#include "ilp/candidates.hpp"
#include "ilp/math.hpp"

namespace ilp::solver {

struct NelderMeadResult {
    Vec3 best;            // the lowest vertex of the final simplex (first one on ties)
    double value;         // its objective value
    size_t index;         // its slot in the final simplex; 0 may still be a moved vertex
    size_t evaluations;   // objective calls, the three initial ones included
};

// Standard coefficients (reflect 1, expand 2, contract 1/2, shrink 1/2), starting from a
// right-angled simplex of edge `step` at `start` (an axis step is mirrored when the first
// choice is not admissible). `start_value` is objective(start), known to the caller. Stops once
// `budget` objective calls are spent, the simplex shrinks below 1 % of `step`, or its values
// agree to a relative 1e-7.
NelderMeadResult nelder_mead_3d(Vec3 start, double start_value, float step, size_t budget,
                                const std::function<double(Vec3)>& objective,
                                const std::function<bool(Vec3)>& admissible);
// The same over (x, y) only, z kept as in `start`: a mounted light moving in its mount's tangent
// coordinates (CandidateSet::MoveFrame with 2 dimensions).
NelderMeadResult nelder_mead_2d(Vec3 start, double start_value, float step, size_t budget,
                                const std::function<double(Vec3)>& objective,
                                const std::function<bool(Vec3)>& admissible);

// An objective value known within bounds, lo <= exact <= hi (exact: lo == hi is the value
// itself). `id` names the point for ScreenedObjective::exact.
struct ScreenedValue {
    double lo = 0, hi = 0;
    bool exact = true;
    size_t id = 0;
    static ScreenedValue known(double v) { return {v, v, true, 0}; }
};

// An objective whose exact value is costly and a cheap bracket of it is not: the simplex asks
// for the exact value only where the brackets do not settle a comparison, so it takes every
// decision it would take on exact values (provided each bracket contains its exact value).
class ScreenedObjective {
public:
    virtual ~ScreenedObjective() = default;
    virtual ScreenedValue screen(Vec3 p) = 0;  // the bracket at p
    virtual double exact(size_t id) = 0;       // the exact value at screen()'s point `id`
};

// One light's simplex search within the admissible space: 3-D for free lights, 2-D in the
// mount's tangent coordinates for mounted ones (CandidateSet::move_frame / place), so every
// point tried is on the mount. `objective` and the returned `best` are world positions.
struct LightMove {
    NelderMeadResult nm;  // nm.best in the search's own coordinates
    Vec3 best;            // the world position of nm.best
};
LightMove simplex_move(const CandidateSet& candidates, Vec3 start, double start_value, float step, size_t budget,
                       const std::function<double(Vec3)>& objective);
// The same on a screened objective: the same moves as on its exact values; nm.value is exact.
LightMove simplex_move(const CandidateSet& candidates, Vec3 start, double start_value, float step, size_t budget,
                       ScreenedObjective& objective);

}  // namespace ilp::solver
