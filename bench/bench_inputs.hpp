// Synthetic estimator inputs shared by the benchmarks (bench_direct, bench_pathtrace,
// bench_opencl) and the OpenCL conformance test: random light positions in a scene's bounds and
// sensors on its upward-facing triangles, the shape of the solver's candidate grid against a
// floor goal. Header-only, on the public API alone, so that tests/ can include it too (it adds
// bench/ to its include path). Each program keeps its own random engine and seed: the values
// are those the programs produced before this header existed, so their figures stay comparable.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <random>
#include <vector>

#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/scene.hpp"

namespace ilp {
namespace bench {

// Sensors on the lowest upward-facing triangles (normal·up >= 0.9, centroid in the bottom
// quarter of the bounds; any upward one when there are none), area-weighted, 1e-3 above.
template <class Rng>
std::vector<SensorPoint> low_floor_sensors(const Scene& scene, size_t count, Rng& rng) {
    const Vec3 up = scene.up();
    const float lo = dot(scene.bounds().lo, up), hi = dot(scene.bounds().hi, up);
    std::vector<uint32_t> tris;
    std::vector<double> cdf;
    for (float band : {0.25f, 1.0f}) {  // low triangles first; any upward one if there are none
        tris.clear();
        cdf.clear();
        double total = 0;
        for (size_t t = 0; t < scene.triangle_count(); ++t) {
            const auto& v = scene.triangles()[t].v;
            const Vec3 c = (scene.positions()[v[0]] + scene.positions()[v[1]] + scene.positions()[v[2]]) / 3.0f;
            if (dot(scene.triangle_normal(t), up) < 0.9f || dot(c, up) > lo + band * (hi - lo)) continue;
            total += scene.triangle_area(t);
            tris.push_back(static_cast<uint32_t>(t));
            cdf.push_back(total);
        }
        if (!tris.empty() && total > 0) break;
    }
    if (tris.empty()) throw Error(scene.source(), 0, "no upward-facing triangles for sensors");
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<SensorPoint> sensors;
    for (size_t i = 0; i < count; ++i) {
        const size_t k = std::lower_bound(cdf.begin(), cdf.end(), u(rng) * cdf.back()) - cdf.begin();
        const auto& v = scene.triangles()[tris[std::min(k, tris.size() - 1)]].v;
        double a = u(rng), b = u(rng);
        if (a + b > 1) a = 1 - a, b = 1 - b;
        const Vec3 p0 = scene.positions()[v[0]], p1 = scene.positions()[v[1]], p2 = scene.positions()[v[2]];
        sensors.push_back({p0 + (p1 - p0) * float(a) + (p2 - p0) * float(b) + up * 1e-3f, up});
    }
    return sensors;
}

// Sensors on every triangle facing up or down (|normal·up| >= 0.9: floors, table tops, and
// floors of inconsistent winding), area-weighted, 1e-3 above them. The side a sensor measures
// is set from the up vector, not from the winding, which several shared scenes get inconsistent.
template <class Rng>
std::vector<SensorPoint> upward_sensors(const Scene& scene, size_t count, Rng& rng) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const Vec3 up = scene.up();
    std::vector<size_t> floors;
    std::vector<double> cdf;
    double total = 0;
    for (size_t i = 0; i < scene.triangle_count(); ++i) {
        float a = scene.triangle_area(i);
        if (!(a > 0.0f) || std::fabs(dot(scene.triangle_normal(i), up)) < 0.9f) continue;
        floors.push_back(i);
        total += a;
        cdf.push_back(total);
    }
    if (floors.empty()) throw Error(scene.source(), 0, "no upward-facing triangles");
    std::vector<SensorPoint> sensors;
    const auto& P = scene.positions();
    for (size_t s = 0; s < count; ++s) {
        double x = u(rng) * total;
        size_t k = std::min(size_t(std::lower_bound(cdf.begin(), cdf.end(), x) - cdf.begin()), floors.size() - 1);
        const Triangle& tri = scene.triangles()[floors[k]];
        float r1 = std::sqrt(u(rng)), r2 = u(rng);
        Vec3 q = P[tri.v[0]] * (1 - r1) + P[tri.v[1]] * (r1 * (1 - r2)) + P[tri.v[2]] * (r1 * r2);
        sensors.push_back({q + up * 1e-3f, up});
    }
    return sensors;
}

// Points uniform in the bounds shrunk by 5 % on every side (lights off the outer walls).
template <class Rng>
std::vector<Vec3> lights_in_inner_bounds(const Bounds& b, size_t count, Rng& rng) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    const Vec3 lo = b.lo + b.extent() * 0.05f, ext = b.extent() * 0.9f;
    std::vector<Vec3> lights;
    lights.reserve(count);
    for (size_t l = 0; l < count; ++l) lights.push_back({lo.x + ext.x * u(rng), lo.y + ext.y * u(rng), lo.z + ext.z * u(rng)});
    return lights;
}

// Points uniform in the whole bounds, one distribution per axis.
template <class Rng>
std::vector<Vec3> lights_in_bounds(const Bounds& b, size_t count, Rng& rng) {
    std::uniform_real_distribution<float> ux(b.lo.x, b.hi.x), uy(b.lo.y, b.hi.y), uz(b.lo.z, b.hi.z);
    std::vector<Vec3> lights(count);
    for (auto& p : lights) p = {ux(rng), uy(rng), uz(rng)};
    return lights;
}

// The OpenCL bench's and conformance test's inputs: upward_sensors, then lights in the inner
// bounds, from one std::mt19937 seeded with `seed`.
struct Inputs {
    std::vector<SensorPoint> sensors;
    std::vector<Vec3> lights;
};

inline Inputs sample_inputs(const Scene& scene, size_t lights, size_t sensors, uint32_t seed) {
    std::mt19937 rng(seed);
    Inputs in;
    in.sensors = upward_sensors(scene, sensors, rng);
    in.lights = lights_in_inner_bounds(scene.bounds(), lights, rng);
    return in;
}

}  // namespace bench
}  // namespace ilp
