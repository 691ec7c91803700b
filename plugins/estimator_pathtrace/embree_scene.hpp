// The scene as the path tracer sees it: an Embree BVH over the triangles plus the per-triangle
// data a Lambertian bounce needs (unit geometric normal, RGB albedo). Owns the Embree handles.
#pragma once
#include <embree3/rtcore.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "ilp/plugin_abi.h"

namespace ilp::pathtrace {

using Float3 = std::array<float, 3>;

class EmbreeScene {
public:
    EmbreeScene(const ilp_scene_desc& desc, unsigned threads);
    ~EmbreeScene();
    EmbreeScene(const EmbreeScene&) = delete;
    EmbreeScene& operator=(const EmbreeScene&) = delete;

    RTCScene handle() const { return scene_; }
    const Float3& normal(unsigned triangle) const { return normals_[triangle]; }
    const Float3& albedo(unsigned triangle) const { return albedo_[triangle]; }
    // Offset applied to path vertices along their oriented normal, in scene units: scaled to the
    // scene so that neither centimetre nor kilometre scenes self-intersect.
    float surface_offset() const { return offset_; }

private:
    RTCDevice device_ = nullptr;
    RTCScene scene_ = nullptr;
    std::vector<Float3> normals_;
    std::vector<Float3> albedo_;
    float offset_ = 1e-4f;
};

// True when nothing in `scene` blocks the ray from `origin` along the unit direction (dx, dy, dz)
// between tnear and tfar: one occlusion ray, counted in `rays`.
inline bool unoccluded(RTCScene scene, RTCIntersectContext& context, const float origin[3], float dx, float dy,
                       float dz, float tnear, float tfar, uint64_t& rays) {
    RTCRay ray;
    ray.org_x = origin[0];
    ray.org_y = origin[1];
    ray.org_z = origin[2];
    ray.dir_x = dx;
    ray.dir_y = dy;
    ray.dir_z = dz;
    ray.tnear = tnear;
    ray.tfar = tfar;
    ray.time = 0.0f;
    ray.mask = 0xFFFFFFFFu;
    ray.id = 0;
    ray.flags = 0;
    ++rays;
    rtcOccluded1(scene, &context, &ray);
    return !(ray.tfar < 0.0f);  // Embree marks an occluded ray with tfar = -inf
}

}  // namespace ilp::pathtrace
