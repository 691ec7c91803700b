// The scene as the path tracer sees it: an Embree BVH over the triangles (the plugins' shared
// builder, plugins/common) plus the per-triangle data a Lambertian bounce needs (unit geometric
// normal, RGB albedo). Owns the Embree handles.
#pragma once
#include <embree3/rtcore.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "embree_scene_builder.hpp"
#include "ilp/plugin_abi.h"

namespace ilp::pathtrace {

using Float3 = std::array<float, 3>;

class EmbreeScene {
public:
    EmbreeScene(const ilp_scene_desc& desc, unsigned threads);
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    RTCScene handle() const { return bvh_.handle(); }
    const Float3& normal(unsigned triangle) const { return normals_[triangle]; }
    const Float3& albedo(unsigned triangle) const { return albedo_[triangle]; }
    // Offset applied to path vertices along their oriented normal, in scene units: scaled to the
    // scene so that neither centimetre nor kilometre scenes self-intersect.
    float surface_offset() const { return offset_; }

private:
    embree::Device device_;
    embree::TriangleScene bvh_;
    std::vector<Float3> normals_;
    std::vector<Float3> albedo_;
    float offset_ = 1e-4f;
};

// embree::unoccluded, counted in `rays`.
inline bool unoccluded(RTCScene scene, RTCIntersectContext& context, const float origin[3], float dx, float dy,
                       float dz, float tnear, float tfar, uint64_t& rays) {
    ++rays;
    return embree::unoccluded(scene, context, origin, dx, dy, dz, tnear, tfar);
}

}  // namespace ilp::pathtrace
