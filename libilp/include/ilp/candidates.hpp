// Candidate lights: unit-flux isotropic point lights at the centres of a fine grid over the
// free space of the scene, thinned by filters (paper §3.3 and §4 "near geometry").
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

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
    float min_distance_goal = 0.5f;       // drop cells closer than this to any sensor (DESIGN §8)
    bool require_visible = true;          // drop cells that see no sensor
    float near_geometry = 0.0f;      // > 0: keep only cells within this distance of geometry
    std::optional<Selector> mounting;     // when set: candidates sit on these surfaces instead
    float mounting_offset = 0.05f;        // ... this far off them, along the measured side
};

struct FilterReport {
    std::string filter;   // e.g. "grid", "free space", "away from goal", "sees a sensor"
    size_t remaining;     // candidates left after this filter
};

class CandidateSet {
public:
    CandidateSet() = default;

    // Builds the grid and applies the filters. Throws ilp::Error when nothing survives
    // (naming the filter that removed the last candidate).
    static CandidateSet build(const Scene& scene, const SensorSet& sensors,
                              const CandidateOptions& options = {});
    // An explicit list (host applications, tests); admissible() then only checks the box.
    static CandidateSet from_positions(std::vector<Vec3> positions, Bounds domain);

    const std::vector<Vec3>& positions() const { return positions_; }
    size_t size() const { return positions_.size(); }
    float cell_size() const { return cell_size_; }
    const Bounds& domain() const { return domain_; }
    const std::vector<FilterReport>& report() const { return report_; }

    // Whether a light may be placed at p during continuous refinement: inside the domain,
    // in free space, and inside any near-geometry / mounting constraint.
    bool admissible(Vec3 p) const;

    struct Constraint;  // internal geometry queries behind admissible()

private:
    std::vector<Vec3> positions_;
    float cell_size_ = 0;
    Bounds domain_;
    std::vector<FilterReport> report_;
    std::shared_ptr<const Constraint> constraint_;
};

}  // namespace ilp
