// Which side of a triangle is measured (sensors) or faces the room (mounted candidates).
// Real scenes have inconsistent winding, so unless the selector names a direction or a side,
// the side is decided by geometry: the side from which more of a fixed set of rays hit something
// faces enclosed space (a floor's upper side sees walls and ceiling, its lower side sees nothing).
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "ilp/math.hpp"
#include "ilp/selector.hpp"

namespace ilp {

class Scene;
namespace geometry { class RayScene; }

namespace geometry {

// Rays per side of the open-space test. Deterministic directions (a Fibonacci lattice over the
// hemisphere), so the answer never depends on a seed.
constexpr int kSideRays = 24;

// +1 when the winding normal's side faces enclosed space, -1 for the opposite side (ties: +1).
int enclosure_side(const Scene& scene, const geometry::RayScene& rays, uint32_t triangle);

// Per scene triangle: 0 not tested yet, +1 / -1 the enclosure_side() answer. Shared by the
// resolvers of several regions so that each triangle is ray-tested once.
using SideCache = std::vector<int8_t>;

// Resolves measured sides for one selector. Not thread-safe; prepare() runs the ray tests of
// all listed triangles in parallel, and normal() then only reads.
class SideResolver {
public:
    SideResolver(const Scene& scene, const Selector& selector, SideCache* shared = nullptr);
    SideResolver(const SideResolver&) = delete;  // side_ may point at own_
    SideResolver& operator=(const SideResolver&) = delete;
    // Ray tests for every listed triangle that needs one (parallel); `rays` is built on demand
    // through `get_rays` so that goals with an explicit facing never pay for a BVH.
    template <class GetRays>
    void prepare(const std::vector<uint32_t>& triangles, GetRays get_rays) {
        if (!needs_rays_) return;
        prepare_with(triangles, get_rays());
    }
    // Unit normal pointing to the measured side (requires prepare() for auto triangles).
    Vec3 normal(uint32_t triangle) const;
    bool needs_rays() const { return needs_rays_; }

private:
    void prepare_with(const std::vector<uint32_t>& triangles, const geometry::RayScene& rays);
    const Scene& scene_;
    const Selector& selector_;
    bool needs_rays_ = false;
    Vec3 direction_;
    bool use_direction_ = false;
    SideCache own_;
    SideCache* side_ = &own_;
};

}  // namespace geometry
}  // namespace ilp
