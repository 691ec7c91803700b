// Candidate lights: unit-flux isotropic point lights at the centres of a fine grid over the
// free space of the scene, thinned by filters (paper §3.3 and §4 "near geometry").
#pragma once
#include "ilp/export.hpp"
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ilp/admissible_space.hpp"
#include "ilp/goal.hpp"
#include "ilp/math.hpp"
#include "ilp/selector.hpp"
#include "ilp/sensor.hpp"

namespace ilp {

class Scene;

struct CandidateOptions {
    float cell_size = 0.0f;          // grid spacing in scene units; 0 = derive from target_count
    size_t target_count = 20000;     // wanted number of grid cells before filtering
    std::optional<Bounds> box;       // candidate domain; default: scene bounds
    float min_distance_geometry = 0.05f;  // drop cells closer than this to any surface
    float min_distance_goal = 0.5f;       // drop cells closer than this to any sensor (docs/method-findings.md)
    bool require_visible = true;          // drop cells that see no sensor
    float near_geometry = 0.0f;      // > 0: keep only cells within this distance of geometry
    std::optional<Selector> mounting;     // when set: candidates sit on these surfaces instead
    float mounting_offset = 0.05f;        // ... this far off them, along the measured side
    // Keep every light in the admissible space (ilp/admissible_space.hpp): the air the goal's
    // surfaces face, not inside closed objects or wall slabs. Off: the old rule (free space that
    // sees a sensor), for comparison only.
    bool admissible_air = true;
    std::optional<AdmissibleSpace> space;  // one already built (e.g. the one that filtered the
                                           // sensors); otherwise built from the sensors here
    AdmissibleSpaceOptions space_options;  // when built here
};

// The goal file's placement rules over `options` (each value the placement states replaces the
// option's; keep_unreachable is the sampler's, see reachability.hpp).
ILP_API CandidateOptions apply_placement(CandidateOptions options, const Placement& placement);

// The placement in force as (name, value) pairs for LightDesign::options: box, distances, mount,
// allow_outside, keep_unreachable, admissible_air (what `ilp render` reads back).
ILP_API std::vector<std::pair<std::string, std::string>> placement_record(const CandidateOptions& options,
                                                                  bool keep_unreachable);

// The admissible space for these candidate options: the options' own space, or one built from
// the sensors (air outside the building is allowed when the box holds none of the inside).
ILP_API AdmissibleSpace build_admissible_space(const Scene& scene, const SensorSet& sensors,
                                       const CandidateOptions& options);

struct FilterReport {
    std::string filter;   // e.g. "grid", "free space", "away from goal", "sees a sensor"
    size_t remaining;     // candidates left after this filter
};

class ILP_API CandidateSet {
public:
    CandidateSet() = default;

    // Builds the grid and applies the filters. Throws ilp::Error when nothing survives
    // (naming the filter that removed the last candidate).
    static CandidateSet build(const Scene& scene, const SensorSet& sensors,
                              const CandidateOptions& options = {});
    // About `wanted` candidates after filtering (the paper's N_L; what `--candidates N` means):
    // the filters remove 40-85 % of a scene's grid, so the grid's cell count (target_count, the
    // first guess being `wanted`) is scaled by the survival ratio and the set rebuilt, until the
    // count lies within 5 % of `wanted` or after 4 rebuilds (the closest set is kept). An
    // explicit cell_size is kept as given (one build). Throws ilp::Error when even a grid of
    // `max_grid_cells` (16M: beyond that the filters take minutes) leaves fewer than 95 % of
    // `wanted`, saying how many it reached.
    static CandidateSet build_admissible(const Scene& scene, const SensorSet& sensors, CandidateOptions options,
                                         size_t wanted, size_t max_grid_cells = size_t(1) << 24);
    // An explicit list (host applications, tests); admissible() then only checks the box.
    static CandidateSet from_positions(std::vector<Vec3> positions, Bounds domain);

    const std::vector<Vec3>& positions() const { return positions_; }
    size_t size() const { return positions_.size(); }
    float cell_size() const { return cell_size_; }
    const Bounds& domain() const { return domain_; }
    const std::vector<FilterReport>& report() const { return report_; }

    // Whether a light may be placed at p, the one definition every stage uses: inside the
    // domain, in the admissible space, at least min_distance_geometry from every surface and
    // min_distance_goal from every sensor, within any near-geometry constraint, and for mounted
    // sets on the mount surface at its offset (within 2 % of the offset, at most 1 mm).
    bool admissible(Vec3 p) const;

    // How a light at p moves during continuous refinement: `dims` orthonormal axes from
    // `origin` (3 for free lights; for mounted sets the 2 tangents of the mount surface).
    struct MoveFrame {
        Vec3 origin;
        Vec3 axis[3];
        int dims = 3;
    };
    MoveFrame move_frame(Vec3 p) const;
    // The position at local coordinates u[0..dims) of a frame; for mounted sets projected onto
    // the mount surface at its offset. Not checked: ask admissible().
    Vec3 place(const MoveFrame& frame, const float* u) const;
    bool mounted() const;
    const AdmissibleSpace* space() const;  // null for explicit sets or admissible_air off

    struct Constraint;  // internal geometry queries behind admissible()

private:
    std::vector<Vec3> positions_;
    float cell_size_ = 0;
    Bounds domain_;
    std::vector<FilterReport> report_;
    std::shared_ptr<const Constraint> constraint_;
};

}  // namespace ilp
