// The light-side first bounce: rays shot from a light land on surfaces at points y; a sensor
// connects to each y with a shadow ray. Combined with the sensor-side first bounce (a gather
// path's first vertex connected to the light) by the balance heuristic, so that the bright spot a
// light makes on a nearby ceiling or wall, which a gather path from a distant sensor rarely hits,
// is sampled from the light's side instead. Per sample of either strategy the first-bounce term
// is rho p_s p_l V / (N p_s + M p_l), with p_s = cos_s cos_y / (pi r^2) the sensor-side and
// p_l = cos_l / (4 pi d^2) the light-side area density, N gather paths and M light paths.
// Unbiased (the two weights sum to one at every y).
//
// The same light samples serve the later bounces (light_connections=K): a gather vertex x_k that
// its path could continue from (k + 1 < bounces) connects to K of the light's samples y with a
// shadow ray, which samples the path sensor ... x_k -> y -> light from the light's side, where the
// gather path samples it by continuing from x_k to y and connecting y to the light. Per path both
// terms are rho_y E(y) p_g / (p_g + K p_l) (times the path's throughput to x_k), p_g =
// cos_x cos_y / (pi r^2) the continuation's area density at y, p_l as above, and E(y) = p_l for
// an isotropic unit-flux light; so near a light, where E(y) ~ 1/d^2 makes a gather path's
// second-bounce connection rare and large, the term stays below rho_y p_g / K. The K samples of
// path p are the stratified indices (p K + i) M / (N K) shifted by one offset per (sensor,
// light), drawn from the seed: each alone is uniform over the M light paths, so the estimate is
// unbiased (a light path that left no sample contributes 0). light_radius clamps only the gather
// paths' connections to the light, not the light-side terms.
#pragma once
#include <cstdint>
#include <vector>

#include "embree_scene.hpp"

namespace ilp::pathtrace {

struct LightSample {
    float position[3];  // hit point, offset off the surface towards the light's side
    float normal[3];    // unit normal towards the light's side
    float albedo[3];
    float light_pdf;    // p_l: cos_l / (4 pi d^2)
};

// A hash of a light's position bits: light paths and the sample offsets depend on the position
// alone, never on the light's index in a block.
uint64_t light_position_key(const float light[3]);

// M light paths of the light at `light` (uniform directions; they depend on the seed and the
// light's position only). Rays that escape or hit a zero-albedo surface leave no sample.
void trace_light_paths(const EmbreeScene& scene, const float light[3], uint64_t seed, uint32_t count,
                       std::vector<LightSample>& out);

// The light-side share of the first-bounce irradiance at a sensor (per unit flux), RGB added to
// out[3]. `gather_paths` is N (the sensor-side strategy's count), `light_paths` M.
uint64_t connect_light_samples(const EmbreeScene& scene, const float sensor_position[3], const float sensor_normal[3],
                               const std::vector<LightSample>& samples, uint32_t gather_paths, uint32_t light_paths,
                               double out[3]);

}  // namespace ilp::pathtrace
