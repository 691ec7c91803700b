#include "geometry/surface_sampling.hpp"

#include <algorithm>
#include <cmath>

#include "ilp/scene.hpp"

namespace ilp {
namespace geometry {

AreaTable area_table(const Scene& scene, const std::vector<uint32_t>& triangles) {
    AreaTable t;
    double sum = 0;
    for (uint32_t tri : triangles) {
        double a = scene.triangle_area(tri);
        if (!(a > 0)) continue;
        sum += a;
        t.triangles.push_back(tri);
        t.cdf.push_back(sum);
    }
    return t;
}

std::vector<SurfaceSample> sample_area(const Scene& scene, const AreaTable& table, size_t n, random::Random& rng) {
    std::vector<SurfaceSample> out;
    if (table.triangles.empty() || n == 0) return out;
    out.reserve(n);
    const double total = table.total();
    const auto& pos = scene.positions();
    for (size_t k = 0; k < n; ++k) {
        double u = (double(k) + rng.uniform()) / double(n) * total;
        size_t i = size_t(std::upper_bound(table.cdf.begin(), table.cdf.end(), u) - table.cdf.begin());
        if (i >= table.triangles.size()) i = table.triangles.size() - 1;
        uint32_t tri = table.triangles[i];
        // Uniform on the triangle: b0 = 1 - sqrt(r1), b1 = sqrt(r1)(1 - r2), b2 = sqrt(r1) r2.
        float r1 = rng.uniform_float(), r2 = rng.uniform_float();
        float s = std::sqrt(r1);
        SurfaceSample smp;
        smp.triangle = tri;
        smp.b0 = 1.0f - s;
        smp.b1 = s * (1.0f - r2);
        smp.b2 = s * r2;
        const Triangle& t = scene.triangles()[tri];
        smp.position = pos[t.v[0]] * smp.b0 + pos[t.v[1]] * smp.b1 + pos[t.v[2]] * smp.b2;
        out.push_back(smp);
    }
    return out;
}

}  // namespace geometry
}  // namespace ilp
