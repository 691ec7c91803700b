// The light-dependent half of the estimator: connect one sensor (exactly, like estimator_direct)
// and its stored path vertices (Monte Carlo) to a set of unit-flux point lights, each weighted by
// its intensity toward the connected point (1/(4 pi), or its emission profile).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "embree_scene.hpp"
#include "gather_paths.hpp"
#include "ilp/plugin_emission.hpp"
#include "light_paths.hpp"
#include "path_sharing.hpp"

namespace ilp::pathtrace {

constexpr uint32_t kMaxLightConnections = 16;

struct ConnectionTask {
    const float* lights = nullptr;  // 3 floats per light
    size_t light_count = 0;
    // Order in which lights share ray packets (a permutation of [0, light_count)): spatially
    // sorted, so the 8 shadow rays leaving a vertex together point in similar directions.
    const uint32_t* order = nullptr;
    // Per light, how it emits (NULL: every light isotropic), and the profiles records index.
    const ilp_light_emission* emission = nullptr;
    const ilp::plugin::EmissionProfiles* profiles = nullptr;
    // N, the number of paths the vertices came from; with members of unequal counts
    // (TileInput::paths) the base count B, the number of batches (path_sharing.hpp).
    uint32_t samples = 1;
    // Lower bound on the squared distance in the path-vertex connections (0 = unbiased).
    float min_distance2 = 0.0f;
    // The light-side first bounce (light_paths.hpp): M paths per light, their samples per light
    // in host order (null when M = 0).
    uint32_t light_paths = 0;
    const std::vector<LightSample>* light_samples = nullptr;
    // The later bounces' light-side strategy (light_paths.hpp): K light samples per gather vertex
    // that is not its path's last possible one (0 = off; at most kMaxLightConnections), the
    // bounce limit that decides it, and the seed of the samples' per (sensor, light) offsets.
    uint32_t light_connections = 0;
    uint32_t bounces = 0;
    uint64_t seed = 1;
    // The block's sensors [sensor_begin, sensor_end): entry (sensor s, light l, channel c) at
    // irradiance[3 * (s - sensor_begin) + l * stride + c].
    size_t sensor_begin = 0, sensor_end = 0;
    float* irradiance = nullptr;
    float* std_error = nullptr;     // same layout, may be NULL
    size_t stride = 3;
};

// One path-sharing tile (path_sharing.hpp): its members, their path vertices and the weights.
struct TileInput {
    const ilp_sensor_desc* sensors = nullptr;  // every sensor; members index into it
    const uint32_t* members = nullptr;
    size_t member_count = 0;
    const std::vector<PathVertex>* const* vertices = nullptr;  // per member
    const ShareWeights* weights = nullptr;  // share_weights(); unused (may be NULL) for one member
    // Paths per member (path_allocation.hpp); NULL: the task's `samples` each.
    const uint32_t* paths = nullptr;
};

// Per-thread buffers of connect_tile.
struct ConnectionScratch {
    std::vector<float> values;
    std::vector<float> shared;
};

// Irradiance of each light at each member of the tile inside the block's sensor range: the exact
// direct term plus the mean over the N path indices (or B batches) of the (shared) path values;
// std_error is the standard error of that mean per channel. Returns the number of shadow rays traced.
uint64_t connect_tile(const EmbreeScene& scene, const TileInput& tile, const ConnectionTask& task,
                      ConnectionScratch& scratch);

}  // namespace ilp::pathtrace
