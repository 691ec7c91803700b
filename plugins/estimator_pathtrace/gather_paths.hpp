// Gather paths: the light-independent half of the estimator. From each sensor, `samples`
// cosine-weighted paths continue cosine-weighted at every Lambertian hit for at most `bounces`
// vertices. With cosine sampling the pi of the BRDF cancels the pdf's, so a vertex's weight is
// the product of the albedos along the path, and the indirect irradiance at the sensor is
//   E_ind = (1/N) sum_paths sum_k (prod_{m<=k} albedo_m) * E_direct(x_k),
// with E_direct(x_k) the direct irradiance on the side the path arrived from. Vertices are traced
// once per sensor and connected to every light later, so the cost of a path is shared by all
// candidate lights; with share > 1 it is shared by the neighbouring sensors too, whose estimate
// then weights every tile member's paths (path_sharing.hpp).
#pragma once
#include <cstdint>
#include <vector>

#include "embree_scene.hpp"

namespace ilp::pathtrace {

constexpr uint32_t kMaxBounces = 8;

struct PathVertex {
    float position[3];    // hit point, already offset off the surface along `normal`
    float normal[3];      // unit geometric normal, turned towards the side the path came from
    float throughput[3];  // product of albedos up to and including this vertex
    uint32_t path;        // which of the sensor's paths (0..samples-1) it belongs to
    uint32_t depth;       // 0 for a path's first vertex, 1 for its second, ...
    // The area density with which the cosine sampling at the point before (the sensor for the
    // first vertex) reaches this one, cos_prev cos_y / (pi r^2); 0 where a cosine is not
    // positive. The light-side strategies (light_paths.hpp) weight against it.
    float pdf;
};

struct GatherSettings {
    uint64_t seed = 1;
    uint32_t samples = 64;
    uint32_t bounces = 2;
    // First-bounce directions from a scrambled Sobol sequence (low_discrepancy.hpp) instead of
    // independent uniforms; later bounces stay independent.
    bool low_discrepancy = true;
};

// Appends sensor `index`'s path vertices to `out`, path after path, in vertex order.
void trace_gather_paths(const EmbreeScene& scene, const ilp_sensor_desc& sensor, size_t index,
                        const GatherSettings& settings, std::vector<PathVertex>& out);

}  // namespace ilp::pathtrace
