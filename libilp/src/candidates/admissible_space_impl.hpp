// The voxel record behind ilp::AdmissibleSpace, shared with the candidate code (which reuses its
// ray scene and asks the same questions per candidate).
#pragma once
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

#include "geometry/ray_scene.hpp"
#include "ilp/admissible_space.hpp"

namespace ilp {

// ILP_NO_EXPORT: a nested type takes the visibility of its exported class; its members are
// internals, not API.
struct ILP_NO_EXPORT AdmissibleSpace::Impl {
    std::shared_ptr<const geometry::RayScene> rays;  // the whole scene
    Vec3 origin;                 // corner of voxel (0, 0, 0)
    float h = 1;                 // voxel edge
    int64_t n[3] = {0, 0, 0};
    std::vector<int32_t> label;  // per voxel: component index, or -1 where a surface touches it
    std::vector<AirComponent> all;        // every component
    std::vector<AirComponent> faced;      // those some sensor faces (what components() returns)
    std::vector<uint8_t> admissible;      // per component
    bool outside_admissible = false;      // points beyond the voxel grid
    double admissible_volume = 0;

    size_t index(int64_t i, int64_t j, int64_t k) const { return size_t((k * n[1] + j) * n[0] + i); }
    bool inside(int64_t i, int64_t j, int64_t k) const {
        return i >= 0 && j >= 0 && k >= 0 && i < n[0] && j < n[1] && k < n[2];
    }
    Vec3 centre(int64_t i, int64_t j, int64_t k) const {
        return origin + Vec3(float(i) + 0.5f, float(j) + 0.5f, float(k) + 0.5f) * h;
    }
    void voxel_of(Vec3 p, int64_t& i, int64_t& j, int64_t& k) const {
        Vec3 q = (p - origin) / h;
        i = int64_t(std::floor(q.x));
        j = int64_t(std::floor(q.y));
        k = int64_t(std::floor(q.z));
    }
    // Component of the first free voxel along the sensor's measured side within a few voxels
    // (reached by a clear segment), or -1.
    int32_t faced_component(const Sensor& s) const;
    bool contains(Vec3 p) const;
};

}  // namespace ilp
