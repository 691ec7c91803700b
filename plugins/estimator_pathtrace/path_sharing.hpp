// Path sharing among neighbouring sensors. Sensors are grouped into tiles of up to G spatial
// neighbours; every sensor of a tile gathers the paths of all its members, not only its own, so
// a sensor's indirect term is estimated from G x N paths for the connection cost of N (the shadow
// rays to the lights are traced once per path vertex, whichever sensor uses it).
//
// A Lambertian path's value after its first vertex y does not depend on the direction it leaves
// y in, so the path traced from member m serves member i as a sample of i's first bounce at the
// area density p_m(y) = cos_m cos_y / (pi r_m^2) V(m, y). The tile's samples are combined by the
// balance heuristic over the members' densities (a multi-sample estimator, one strategy per
// member, N samples each): member i weights the path of m through y by
//   w_i(y) = G_i(y) / sum_u G_u(y),   G_u(y) = V(u, y) cos_u cos_y / r_u^2,
// and its indirect term is (1/N) sum over all G x N paths of w_i(y) x (path value). Since
// sum_m p_m w_i / p_i = 1 wherever i sees y, the estimate is unbiased; with G = 1 the weight is 1
// and it is the plain per-sensor estimator. The weights depend on the geometry alone (one
// visibility ray per member and path), so they are computed once per sensor set.
//
// Members may trace different numbers of paths n_m (path_allocation.hpp). The balance heuristic
// then weights by the sample counts: the estimate is (1/B) sum over all paths of
// w_i(y) x (path value) with
//   w_i(y) = B G_i(y) / sum_u n_u G_u(y),
// B the base path count (`samples`), which is the weight above when every n_m = N = B. Path p of
// member m goes to batch p mod B; the B batch sums give the estimate's standard error.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "embree_scene.hpp"
#include "gather_paths.hpp"

namespace ilp::pathtrace {

struct SensorTiles {
    std::vector<uint32_t> members;  // sensor indices, tile after tile
    std::vector<size_t> begin;      // tile t holds members[begin[t] .. begin[t + 1])
    size_t tile_count() const { return begin.empty() ? 0 : begin.size() - 1; }
    size_t size(size_t t) const { return begin[t + 1] - begin[t]; }
    const uint32_t* of(size_t t) const { return members.data() + begin[t]; }
};

// Tiles of up to `tile_size` sensors, consecutive along a Morton curve over the sensors'
// positions (ties keep the host's order): a function of the sensor set alone.
SensorTiles group_sensors(const ilp_sensor_desc* sensors, size_t count, uint32_t tile_size);

// Member i's non-zero weights over the tile's paths, member after member: entries
// [begin[i], begin[i + 1]) of `path` (first[m] + p: path p of member m, first[m] = the paths of
// the members before m) and `weight`, in increasing path order. A sensor that cannot see a path's first vertex gives it no entry.
struct ShareWeights {
    std::vector<uint32_t> begin;
    std::vector<uint32_t> path;
    std::vector<float> weight;
    size_t bytes() const { return 4 * (begin.size() + path.size() + weight.size()); }
};

// The weights of one tile of G members, member m with paths[m] paths, B = `batches`.
// `vertices[m]` are member m's path vertices (trace_gather_paths). Returns the visibility rays
// traced.
uint64_t share_weights(const EmbreeScene& scene, const ilp_sensor_desc* sensors, const uint32_t* members,
                       size_t member_count, const std::vector<PathVertex>* const* vertices, const uint32_t* paths,
                       uint32_t batches, ShareWeights& out);

}  // namespace ilp::pathtrace
