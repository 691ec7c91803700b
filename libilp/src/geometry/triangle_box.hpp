// Exact triangle / axis-aligned box overlap by the separating axis theorem: a triangle and a box
// are disjoint exactly when their projections are disjoint on one of 13 axes (the 3 box axes,
// the triangle's normal, and the 9 cross products of a triangle edge with a box axis). Used to
// voxelise a scene conservatively (every voxel a triangle touches), which keeps thin walls
// watertight for a 6-connected flood fill.
#pragma once
#include <algorithm>
#include <cmath>

#include "ilp/math.hpp"

namespace ilp::geometry {

// Whether triangle (a, b, c) touches the box centred at `centre` with half-extents `half`.
inline bool triangle_overlaps_box(Vec3 a, Vec3 b, Vec3 c, Vec3 centre, Vec3 half) {
    // Work relative to the box centre.
    const Vec3 v[3] = {a - centre, b - centre, c - centre};
    // Box axes: the triangle's bounds against the box.
    for (int k = 0; k < 3; ++k) {
        float lo = std::min({v[0][k], v[1][k], v[2][k]}), hi = std::max({v[0][k], v[1][k], v[2][k]});
        if (lo > half[k] || hi < -half[k]) return false;
    }
    const Vec3 e[3] = {v[1] - v[0], v[2] - v[1], v[0] - v[2]};
    // Edge x box-axis: axis = unit_k x e_i, i.e. components (0, -e.z, e.y) for k = x, etc.
    for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < 3; ++k) {
            Vec3 axis;
            if (k == 0) axis = Vec3(0, -e[i].z, e[i].y);
            else if (k == 1) axis = Vec3(e[i].z, 0, -e[i].x);
            else axis = Vec3(-e[i].y, e[i].x, 0);
            float p0 = dot(v[0], axis), p1 = dot(v[1], axis), p2 = dot(v[2], axis);
            float r = half.x * std::fabs(axis.x) + half.y * std::fabs(axis.y) + half.z * std::fabs(axis.z);
            if (std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r) return false;
        }
    }
    // The triangle's plane.
    Vec3 n = cross(e[0], e[1]);
    float d = dot(n, v[0]);
    float r = half.x * std::fabs(n.x) + half.y * std::fabs(n.y) + half.z * std::fabs(n.z);
    return std::fabs(d) <= r;
}

}  // namespace ilp::geometry
