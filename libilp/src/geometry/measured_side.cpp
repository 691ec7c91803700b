#include "geometry/measured_side.hpp"

#include <cmath>

#include "parallel/parallel_for.hpp"
#include "geometry/ray_scene.hpp"
#include "ilp/error.hpp"
#include "ilp/scene.hpp"

namespace ilp {
namespace geometry {

namespace {

// Orthonormal frame around n (Duff et al. 2017, branchless).
void frame(Vec3 n, Vec3& t, Vec3& b) {
    float sign = std::copysign(1.0f, n.z);
    float a = -1.0f / (sign + n.z);
    float c = n.x * n.y * a;
    t = {1.0f + sign * n.x * n.x * a, sign * c, -sign * n.x};
    b = {c, sign + n.y * n.y * a, -n.y};
}

struct Lattice {
    Vec3 dir[kSideRays];  // local frame, z up: uniform in solid angle over the hemisphere
    Lattice() {
        const float golden = 2.39996322972865332f;  // pi (3 - sqrt 5)
        for (int i = 0; i < kSideRays; ++i) {
            // z from 0.05: nearly tangent rays graze the triangle's own neighbours and tell
            // nothing about which side is enclosed.
            float z = 0.05f + 0.95f * (float(i) + 0.5f) / float(kSideRays);
            float r = std::sqrt(std::max(0.0f, 1.0f - z * z));
            float phi = golden * float(i);
            dir[i] = {r * std::cos(phi), r * std::sin(phi), z};
        }
    }
};

}  // namespace

int enclosure_side(const Scene& scene, const geometry::RayScene& rays, uint32_t triangle) {
    static const Lattice lattice;
    Vec3 n = scene.triangle_normal(triangle);
    if (length(n) == 0) return 1;
    const Triangle& tri = scene.triangles()[triangle];
    const auto& p = scene.positions();
    Vec3 c = (p[tri.v[0]] + p[tri.v[1]] + p[tri.v[2]]) / 3.0f;
    Vec3 t, b;
    frame(n, t, b);
    float eps = rays.epsilon();
    int hits[2] = {0, 0};
    for (int side = 0; side < 2; ++side) {
        float s = side == 0 ? 1.0f : -1.0f;
        Vec3 o = c + n * (s * eps);
        for (const Vec3& l : lattice.dir) {
            Vec3 d = t * l.x + b * l.y + n * (s * l.z);
            if (rays.occluded_ray(o, d, eps, INFINITY)) ++hits[side];
        }
    }
    return hits[1] > hits[0] ? -1 : 1;
}

SideResolver::SideResolver(const Scene& scene, const Selector& selector, SideCache* shared)
    : scene_(scene), selector_(selector) {
    if (shared) side_ = shared;
    if (selector.side == SideRule::Auto) {
        if (!selector.facing.empty() && selector.facing != "horizontal") {
            direction_ = resolve_direction(selector.facing, scene);
            use_direction_ = true;
        } else {
            needs_rays_ = true;
            if (side_->size() != scene.triangle_count()) side_->assign(scene.triangle_count(), 0);
        }
    }
}

void SideResolver::prepare_with(const std::vector<uint32_t>& triangles, const geometry::RayScene& rays) {
    std::vector<uint32_t> todo;
    SideCache& side = *side_;
    for (uint32_t t : triangles)
        if (side[t] == 0) {
            side[t] = 2;  // mark queued, so duplicates are tested once
            todo.push_back(t);
        }
    std::vector<int8_t> result(todo.size());
    parallel::parallel_chunks(todo.size(), 64, [&](size_t lo, size_t hi) {
        for (size_t i = lo; i < hi; ++i) result[i] = int8_t(enclosure_side(scene_, rays, todo[i]));
    });
    for (size_t i = 0; i < todo.size(); ++i) side[todo[i]] = result[i];
}

Vec3 SideResolver::normal(uint32_t triangle) const {
    Vec3 n = scene_.triangle_normal(triangle);
    switch (selector_.side) {
        case SideRule::Front: return n;
        case SideRule::Back: return -n;
        case SideRule::Auto: break;
    }
    if (use_direction_) return dot(n, direction_) >= 0 ? n : -n;
    int8_t s = (*side_)[triangle];
    if (s != 1 && s != -1) throw Error("internal: measured side of triangle " + std::to_string(triangle) + " not prepared");
    return s > 0 ? n : -n;
}

}  // namespace geometry
}  // namespace ilp
