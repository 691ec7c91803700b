// The admissible space: the air of the building that the goal's surfaces face, where a light can
// be installed. One definition, used by the candidate grid, every stage of the search, the
// refinement, the baselines and the final check of a design (docs/design.md, "Admissible space").
//
// Built as a voxel flood fill of free space: voxels touched by any triangle are solid (so the
// answer does not depend on winding, normals or manifoldness), the remaining voxels fall into
// connected components (6-connected), and a component is admissible air when the measured side
// of some sensor opens onto it and it is room-sized. Closed objects (a sofa modelled as a box
// without bottom standing on the floor, a counter, a wall slab) are separate, small components:
// the sensors under them face a cavity no light can be installed in.
#pragma once
#include "ilp/export.hpp"
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "ilp/math.hpp"
#include "ilp/sensor.hpp"

namespace ilp {

class Scene;

struct AdmissibleSpaceOptions {
    float voxel_size = 0;              // scene units; 0 = the largest that keeps voxel_budget
    size_t voxel_budget = size_t(1) << 22;  // voxels over the scene's bounds (4 M: 20 MB)
    // A component the sensors face is admissible when it is the largest one, or when it is at
    // least this tall (along up) and this voluminous, both relative to the largest: furniture
    // cavities are low or small, rooms closed off from the main space (a storey, a room without
    // a door opening) are neither.
    float min_height_fraction = 0.6f;
    float min_volume_fraction = 0.02f;
    // Air outside the building (the component touching the scene's bounds) is admissible only
    // when it is the largest space the sensors face (an open scene), or when this is set (lights
    // on a facade, in a courtyard).
    bool outside_allowed = false;
};

// One connected component of free voxels.
struct AirComponent {
    double volume = 0;        // scene units^3
    Bounds bounds;            // of its voxels
    size_t sensors = 0;       // sensors whose measured side opens onto it
    bool outside = false;     // touches the scene's bounds
    bool admissible = false;
};

class ILP_API AdmissibleSpace {
public:
    AdmissibleSpace() = default;
    // `seeds`: the sensors whose measured sides define which air counts (normally the goal's
    // sensors as first sampled). Throws ilp::Error on an absurd voxel size.
    static AdmissibleSpace build(const Scene& scene, const SensorSet& seeds,
                                 const AdmissibleSpaceOptions& options = {});

    bool valid() const { return impl_ != nullptr; }
    // Whether p lies in admissible air (exact near surfaces: a point in a voxel that a surface
    // touches counts when a clear segment joins it to the centre of an admissible neighbour).
    bool contains(Vec3 p) const;
    // Whether light from the admissible space can arrive at the sensor's measured side: the
    // side opens onto an admissible component (or onto no free voxel at all, e.g. a gap finer
    // than the voxels: then the sensor is kept).
    bool faces_admissible(const Sensor& sensor) const;

    float voxel_size() const;
    const std::vector<AirComponent>& components() const;  // only those some sensor faces
    // Volume of admissible air, scene units^3.
    double admissible_volume() const;
    // Whether some admissible free voxel lies inside the box.
    bool any_admissible_in(const Bounds& box) const;

    struct Impl;
    const Impl* internals() const { return impl_.get(); }  // for libilp's own candidate code

private:
    std::shared_ptr<const Impl> impl_;
};

}  // namespace ilp
