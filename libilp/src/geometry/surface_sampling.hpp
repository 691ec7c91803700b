// Points spread uniformly by area over a set of triangles, stratified along the area CDF so that
// a small count still covers every part of a large surface (sensors, mounted candidates).
#pragma once
#include <cstdint>
#include <vector>

#include "random/random.hpp"
#include "ilp/math.hpp"

namespace ilp {

class Scene;

namespace geometry {

struct SurfaceSample {
    uint32_t triangle;
    float b0, b1, b2;  // barycentric weights of the triangle's vertices
    Vec3 position;
};

// Cumulative areas of `triangles` (double: 10^6 small triangles must not lose the last ones).
struct AreaTable {
    std::vector<uint32_t> triangles;  // those with positive area, in input order
    std::vector<double> cdf;          // cdf[i] = total area of triangles[0..i]
    double total() const { return cdf.empty() ? 0.0 : cdf.back(); }
};
AreaTable area_table(const Scene& scene, const std::vector<uint32_t>& triangles);

// n samples: sample k picks its triangle at area fraction (k + u_k) / n, then a uniform point
// inside it. Deterministic for a given Random state.
std::vector<SurfaceSample> sample_area(const Scene& scene, const AreaTable& table, size_t n, random::Random& rng);

}  // namespace geometry
}  // namespace ilp
