#include "light_connection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ilp/splitmix64.hpp"

namespace ilp::pathtrace {
namespace {

constexpr float kInv4Pi = 0.0795774715459476678844f;  // intensity of a unit-flux isotropic light
constexpr double kPi = 3.14159265358979323846;
// Shadow rays stop just short of the light so a light lying on a surface is not self-occluded.
constexpr float kShadowShorten = 1.0f - 1e-4f;
// The sensor's shadow ray starts this far out, as estimator_direct's does; path vertices are
// already offset off their surface and start at 0. (kSensorTnear is estimator_direct's kTNear.)
constexpr float kSensorTnear = 1e-5f;

// A light's intensity per unit flux toward the point at offset (dx, dy, dz) / d from it (the
// connection's direction reversed): 1/(4 pi) when isotropic.
struct LightIntensity {
    const ilp_light_emission* emission = nullptr;  // NULL or ILP_ISOTROPIC: isotropic
    const ilp::plugin::EmissionProfiles* profiles = nullptr;
    bool isotropic() const { return !emission || emission->profile == ILP_ISOTROPIC; }
    float toward_point(float dx, float dy, float dz, float d) const {
        if (isotropic()) return kInv4Pi;
        const float leaving[3] = {-dx / d, -dy / d, -dz / d};
        return profiles->toward(*emission, leaving);
    }
    // The factor still owed by a lane's weight once its shadow ray is known to be clear (the
    // lookup is done for visible connections only; an isotropic weight already holds it).
    float owed(const RTCRay8& packet, int j) const {
        if (isotropic()) return 1.0f;
        const float leaving[3] = {-packet.dir_x[j], -packet.dir_y[j], -packet.dir_z[j]};
        return profiles->toward(*emission, leaving);
    }
};

// M of the light-side first bounce for this light: light_paths for an isotropic light, 0 for
// one with an emission profile (the light paths are emitted isotropically, so they would not
// sample its distribution; such a light is gathered by the sensor-side paths alone, which stay
// unbiased, only noisier).
uint32_t light_side_paths(const ConnectionTask& task, size_t light) {
    if (task.light_paths == 0 || !task.light_samples) return 0;
    if (task.emission && task.emission[light].profile != ILP_ISOTROPIC) return 0;
    return task.light_paths;
}

// K of the later bounces' light-side strategy for this light: 0 wherever it has no light paths.
uint32_t light_side_connections(const ConnectionTask& task, size_t light) {
    return light_side_paths(task, light) > 0 ? task.light_connections : 0;
}

// The shift of a (sensor, light)'s stratified sample indices (light_paths.hpp), from the seed.
uint64_t sample_offset(const ConnectionTask& task, size_t sensor, const float* light) {
    return splitmix64(task.seed ^ splitmix64(light_position_key(light) ^ splitmix64(0x4C43u + uint64_t(sensor)))) %
           uint64_t(task.light_paths);
}

// Light sample i (of K) of path `path`: stratified over the N paths, shifted by the offset; null
// where that index is a light path that left no sample.
const LightSample* picked_sample(const ConnectionTask& task, size_t light, uint64_t offset, uint32_t path, uint32_t i) {
    const uint64_t m = task.light_paths, k = task.light_connections, n = task.samples;
    const uint64_t j = ((uint64_t(path) * k + i) * m / (n * k) + offset) % m;
    const std::vector<LightSample>& list = task.light_samples[light];
    return j < list.size() ? &list[j] : nullptr;
}

LightIntensity intensity_of(const ConnectionTask& task, size_t light) {
    LightIntensity li;
    if (task.emission) {
        li.emission = &task.emission[light];
        li.profiles = task.profiles;
    }
    return li;
}

// estimator_direct's formula and operation order, E = I * max(0, n.w) / d^2 * V, so that
// bounces=0 reproduces it to float precision.
float direct_irradiance(RTCScene scene, RTCIntersectContext& context, const float p[3],
                        const float n[3], const float* light, const LightIntensity& li, uint64_t& rays) {
    const float wx = light[0] - p[0], wy = light[1] - p[1], wz = light[2] - p[2];
    const float n_dot_w = n[0] * wx + n[1] * wy + n[2] * wz;
    if (!(n_dot_w > 0.0f)) return 0.0f;  // back side, or light in the sensor's plane
    const float d2 = wx * wx + wy * wy + wz * wz;
    const float d = std::sqrt(d2);
    if (!unoccluded(scene, context, p, wx / d, wy / d, wz / d, kSensorTnear, d * kShadowShorten, rays)) return 0.0f;
    return li.toward_point(wx, wy, wz, d) * n_dot_w / (d2 * d);
}

constexpr int kLanes = 8;

// Empty packet: every lane invalid, with harmless ray data (Embree reads all lanes).
void clear_packet(RTCRay8& packet, int valid[kLanes], float weight[kLanes]) {
    for (int j = 0; j < kLanes; ++j) {
        valid[j] = 0;
        packet.org_x[j] = packet.org_y[j] = packet.org_z[j] = 0.0f;
        packet.dir_x[j] = packet.dir_y[j] = 0.0f;
        packet.dir_z[j] = 1.0f;
        packet.tnear[j] = 0.0f;
        packet.tfar[j] = 0.0f;
        packet.time[j] = 0.0f;
        packet.mask[j] = 0xFFFFFFFFu;
        packet.id[j] = 0;
        packet.flags[j] = 0;
        weight[j] = 0.0f;
    }
}

// Lane j := a valid shadow ray from v's position along the unit direction (ux, uy, uz), ending
// just short of the distance d (kShadowShorten): what both kinds of lane below share.
void aim_lane(RTCRay8& packet, int valid[kLanes], int j, const PathVertex& v, float ux, float uy, float uz, float d) {
    valid[j] = -1;
    packet.org_x[j] = v.position[0];
    packet.org_y[j] = v.position[1];
    packet.org_z[j] = v.position[2];
    packet.dir_x[j] = ux;
    packet.dir_y[j] = uy;
    packet.dir_z[j] = uz;
    packet.tfar[j] = d * kShadowShorten;
}

// Lane j := the shadow ray from vertex v to the light, or stays invalid when the light is behind
// the vertex's surface. Both packet layouts below build their rays here, so a (vertex, light)
// ray is bit-identical whichever packet it travels in; Embree decides each lane on its own, so
// the result does not depend on the packet mates (the tiling tests check it).
bool set_lane(RTCRay8& packet, int valid[kLanes], float weight[kLanes], int j, const PathVertex& v,
              const float* light, const LightIntensity& li, float min_distance2, float mis_n, float mis_m,
              float mis_k) {
    const float dx = light[0] - v.position[0], dy = light[1] - v.position[1],
                dz = light[2] - v.position[2];
    const float d2 = dx * dx + dy * dy + dz * dz;
    if (!(d2 > 0.0f)) return false;
    const float d = std::sqrt(d2);
    const float cosine = (v.normal[0] * dx + v.normal[1] * dy + v.normal[2] * dz) / d;
    if (!(cosine > 0.0f)) return false;
    aim_lane(packet, valid, j, v, dx / d, dy / d, dz / d, d);
    weight[j] = (li.isotropic() ? kInv4Pi : 1.0f) * cosine / std::fmax(d2, min_distance2);
    if (mis_m > 0.0f && v.pdf > 0.0f) {
        // Balance heuristic against the light-side strategies (light_paths.hpp): the first
        // bounce's M light paths, a later bounce's K light samples connected to the vertex
        // before; mis_m and mis_k are 0 for a light with an emission profile (it has no
        // light-side strategy, see light_side_paths()).
        if (v.depth == 0) {
            const float ps = mis_n * v.pdf, pl = mis_m * kInv4Pi * cosine / d2;
            weight[j] *= ps / (ps + pl);
        } else if (mis_k > 0.0f) {
            const float pl = mis_k * kInv4Pi * cosine / d2;
            weight[j] *= v.pdf / (v.pdf + pl);
        }
    }
    return true;
}

// Lane j := the shadow ray from vertex v to the light sample y (the later bounces' light-side
// strategy, light_paths.hpp), weight[j] = p_g p_l / (p_g + K p_l); stays invalid where either
// surface faces away from the other.
bool set_sample_lane(RTCRay8& packet, int valid[kLanes], float weight[kLanes], int j, const PathVertex& v,
                     const LightSample& y, float mis_k) {
    const float dx = y.position[0] - v.position[0], dy = y.position[1] - v.position[1],
                dz = y.position[2] - v.position[2];
    const float r2 = dx * dx + dy * dy + dz * dz;
    if (!(r2 > 0.0f)) return false;
    const float r = std::sqrt(r2);
    const float cos_x = (v.normal[0] * dx + v.normal[1] * dy + v.normal[2] * dz) / r;
    const float cos_y = -(y.normal[0] * dx + y.normal[1] * dy + y.normal[2] * dz) / r;
    if (!(cos_x > 0.0f) || !(cos_y > 0.0f)) return false;
    const double pg = double(cos_x) * cos_y / (kPi * double(r2)), pl = y.light_pdf;
    aim_lane(packet, valid, j, v, dx / r, dy / r, dz / r, r);
    weight[j] = static_cast<float>(pg * pl / (pg + double(mis_k) * pl));
    return true;
}

// Per-entry sums over the N path indices of the (shared) path values and their squares.
struct PathSums {
    double sum[3] = {}, sum2[3] = {};
    void add(const double x[3]) {
        for (int c = 0; c < 3; ++c) {
            sum[c] += x[c];
            sum2[c] += x[c] * x[c];
        }
    }
};

// Entry (sensor s, light l) of the block.
void write_entry(const ConnectionTask& task, size_t s, size_t l, float direct, const PathSums& sums) {
    const double n = task.samples;
    float* out = task.irradiance + 3 * (s - task.sensor_begin) + l * task.stride;
    float* err = task.std_error ? task.std_error + 3 * (s - task.sensor_begin) + l * task.stride : nullptr;
    for (int c = 0; c < 3; ++c) {
        const double mean = sums.sum[c] / n;
        out[c] = direct + static_cast<float>(mean);
        if (!err) continue;
        // Standard error of the mean over the N path indices, as if they were independent (with
        // the first bounce's scrambled Sobol points they are stratified, so this overstates the
        // error); the direct term is exact. With one path the spread cannot be estimated, so the
        // estimate itself is reported (a 100 % relative error) rather than a false zero.
        if (task.samples > 1) {
            const double var = (sums.sum2[c] - sums.sum[c] * mean) / (n - 1.0);
            err[c] = static_cast<float>(std::sqrt(std::fmax(var, 0.0) / n));
        } else {
            err[c] = static_cast<float>(std::fabs(mean));
        }
    }
}

// Path values of one member's paths: values[(path * kLanes + lane) * 3 + c], summed in vertex
// order whichever packet layout computed them, so every entry is bit-identical across layouts.
inline void add_value(float* values, const PathVertex& v, int lane, float weight) {
    float* out = values + (size_t(v.path) * kLanes + size_t(lane)) * 3;
    for (int c = 0; c < 3; ++c) out[c] += v.throughput[c] * weight;
}

// A light-sample connection's value: the path's throughput to v times y's albedo and the weight.
inline void add_sample_value(float* values, const PathVertex& v, int lane, const LightSample& y, float weight) {
    float* out = values + (size_t(v.path) * kLanes + size_t(lane)) * 3;
    for (int c = 0; c < 3; ++c) out[c] += v.throughput[c] * (y.albedo[c] * weight);
}

// Whether vertex v connects to light samples: its path could have continued past it.
inline bool continues(const ConnectionTask& task, const PathVertex& v) { return v.depth + 1 < task.bounces; }

// Eight lights at once: one packet per vertex, a ray to each light. With the lights spatially
// sorted the rays share an origin and roughly a direction; measured 1.2x faster than the layout
// below for whole matrices.
// A vertex's light-sample connections then follow its light connections, in the same order as
// in connect_one_light().
void connect_eight_lights(const EmbreeScene& scene, RTCIntersectContext& context,
                          const PathVertex* vertices, size_t vertex_count, const ConnectionTask& task,
                          const uint32_t* lights, size_t sensor, float* values, uint64_t& rays) {
    alignas(32) RTCRay8 packet;
    alignas(32) int valid[kLanes];
    float weight[kLanes];
    uint32_t k_of[kLanes];
    uint64_t offset[kLanes];
    const LightSample* picked[kLanes];
    bool any_k = false;
    for (int j = 0; j < kLanes; ++j) {
        k_of[j] = light_side_connections(task, lights[j]);
        offset[j] = k_of[j] > 0 ? sample_offset(task, sensor, task.lights + 3 * size_t(lights[j])) : 0;
        any_k |= k_of[j] > 0;
    }
    for (size_t i = 0; i < vertex_count; ++i) {
        const PathVertex& v = vertices[i];
        clear_packet(packet, valid, weight);
        bool any = false;
        for (int j = 0; j < kLanes; ++j)
            any |= set_lane(packet, valid, weight, j, v, task.lights + 3 * size_t(lights[j]),
                            intensity_of(task, lights[j]), task.min_distance2, float(task.samples),
                            float(light_side_paths(task, lights[j])), float(k_of[j]));
        if (any) {
            rtcOccluded8(valid, scene.handle(), &context, &packet);
            for (int j = 0; j < kLanes; ++j) {
                if (!valid[j]) continue;
                ++rays;
                if (packet.tfar[j] >= 0.0f)
                    add_value(values, v, j, weight[j] * intensity_of(task, lights[j]).owed(packet, j));
            }
        }
        if (!any_k || !continues(task, v)) continue;
        for (uint32_t q = 0; q < task.light_connections; ++q) {
            clear_packet(packet, valid, weight);
            any = false;
            for (int j = 0; j < kLanes; ++j) {
                picked[j] = k_of[j] > 0 ? picked_sample(task, lights[j], offset[j], v.path, q) : nullptr;
                if (picked[j]) any |= set_sample_lane(packet, valid, weight, j, v, *picked[j], float(k_of[j]));
            }
            if (!any) continue;
            rtcOccluded8(valid, scene.handle(), &context, &packet);
            for (int j = 0; j < kLanes; ++j) {
                if (!valid[j]) continue;
                ++rays;
                if (packet.tfar[j] >= 0.0f) add_sample_value(values, v, j, *picked[j], weight[j]);
            }
        }
    }
}

// One light: packets of 8 consecutive vertices. This keeps every lane busy when a block has
// fewer than 8 lights, as in refinement's one-light calls (measured 1.3-2.2x faster there).
// With light-sample connections their packets are traced first, so that each vertex's values
// are added in the order of connect_eight_lights() (its light, then its samples).
void connect_one_light(const EmbreeScene& scene, RTCIntersectContext& context,
                       const PathVertex* vertices, size_t vertex_count, const ConnectionTask& task,
                       size_t light_index, size_t sensor, float* values, int lane, uint64_t& rays) {
    const float* light = task.lights + 3 * light_index;
    const LightIntensity li = intensity_of(task, light_index);
    const uint32_t side_paths = light_side_paths(task, light_index);
    const uint32_t k = light_side_connections(task, light_index);
    const uint64_t offset = k > 0 ? sample_offset(task, sensor, light) : 0;
    alignas(32) RTCRay8 packet;
    alignas(32) int valid[kLanes];
    float weight[kLanes];
    alignas(32) RTCRay8 sample_packet;
    alignas(32) int sample_valid[kLanes];
    int sample_visible[kMaxLightConnections][kLanes];
    float sample_weight[kMaxLightConnections][kLanes];
    const LightSample* picked[kMaxLightConnections][kLanes];
    for (size_t i0 = 0; i0 < vertex_count; i0 += kLanes) {
        const int lanes = static_cast<int>(std::min<size_t>(kLanes, vertex_count - i0));
        for (uint32_t q = 0; q < k; ++q) {
            clear_packet(sample_packet, sample_valid, sample_weight[q]);
            bool any = false;
            for (int j = 0; j < lanes; ++j) {
                const PathVertex& v = vertices[i0 + j];
                picked[q][j] = continues(task, v) ? picked_sample(task, light_index, offset, v.path, q) : nullptr;
                if (picked[q][j])
                    any |= set_sample_lane(sample_packet, sample_valid, sample_weight[q], j, v, *picked[q][j], float(k));
            }
            if (any) rtcOccluded8(sample_valid, scene.handle(), &context, &sample_packet);
            for (int j = 0; j < kLanes; ++j) {
                sample_visible[q][j] = 0;
                if (!sample_valid[j]) continue;
                ++rays;
                sample_visible[q][j] = sample_packet.tfar[j] >= 0.0f ? 1 : 0;
            }
        }
        clear_packet(packet, valid, weight);
        bool any = false;
        for (int j = 0; j < lanes; ++j)
            any |= set_lane(packet, valid, weight, j, vertices[i0 + j], light, li, task.min_distance2,
                            float(task.samples), float(side_paths), float(k));
        if (any) rtcOccluded8(valid, scene.handle(), &context, &packet);
        for (int j = 0; j < lanes; ++j) {
            const PathVertex& v = vertices[i0 + j];
            if (valid[j]) {
                ++rays;
                if (packet.tfar[j] >= 0.0f) add_value(values, v, lane, weight[j] * li.owed(packet, j));
            }
            for (uint32_t q = 0; q < k; ++q)
                if (sample_visible[q][j]) add_sample_value(values, v, lane, *picked[q][j], sample_weight[q][j]);
        }
    }
}

// Member i's sums over the path indices: its own path values (one member, n = its paths), or,
// with a tile of G members, over the n = B batches x_b = sum of w_i(m, p) value(m, p) over the
// paths p = b mod B of every member m (path_sharing.hpp), in a fixed order.
void sum_paths(const TileInput& tile, size_t i, size_t samples, int count, const float* values,
               std::vector<float>& x, PathSums sums[kLanes]) {
    const size_t g = tile.member_count, n = samples, row = n * kLanes * 3;
    if (g == 1) {
        for (size_t p = 0; p < n; ++p)
            for (int j = 0; j < count; ++j) {
                const float* v = values + (p * kLanes + size_t(j)) * 3;
                const double d[3] = {v[0], v[1], v[2]};
                sums[j].add(d);
            }
        return;
    }
    // In float, in a fixed order (the weights' path order): the per-path products are the
    // cost of sharing (G x N per entry and channel), so they are kept cheap.
    x.assign(row, 0.0f);
    const ShareWeights& w = *tile.weights;
    const int width = 3 * count;
    // The columns come in increasing order, member after member (first[m] + p), so the batch is
    // tracked instead of dividing. A full block of 8 lights (the matrix's case) takes a
    // fixed-width loop the compiler unrolls and vectorises.
    size_t member = 0, member_first = 0, member_end = tile.paths ? tile.paths[0] : n;
    for (uint32_t k = w.begin[i]; k < w.begin[i + 1]; ++k) {
        const uint32_t col = w.path[k];
        while (col >= member_end) {
            member_first = member_end;
            member_end += tile.paths ? tile.paths[++member] : n;
        }
        const float wp = w.weight[k];
        const float* v = values + size_t(col) * kLanes * 3;
        size_t batch = size_t(col) - member_first;
        while (batch >= n) batch -= n;
        float* out = x.data() + batch * kLanes * 3;
        if (count == kLanes) {
            for (int e = 0; e < 3 * kLanes; ++e) out[e] += wp * v[e];
        } else {
            for (int e = 0; e < width; ++e) out[e] += wp * v[e];
        }
    }
    for (size_t p = 0; p < n; ++p)
        for (int j = 0; j < count; ++j) {
            const float* v = x.data() + (p * kLanes + size_t(j)) * 3;
            const double d[3] = {v[0], v[1], v[2]};
            sums[j].add(d);
        }
}

}  // namespace

uint64_t connect_tile(const EmbreeScene& scene, const TileInput& tile, const ConnectionTask& shared_task,
                      ConnectionScratch& scratch) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    // Left incoherent: RTC_INTERSECT_CONTEXT_FLAG_COHERENT measured 15-20 % slower here.
    uint64_t rays = 0;
    const size_t g = tile.member_count;
    // One member: the mean over its own paths (and its count in light_paths' balance heuristic).
    ConnectionTask task = shared_task;
    if (g == 1 && tile.paths) task.samples = tile.paths[0];
    const size_t n = task.samples, stride = kLanes * 3;
    // Member m's path values start at path first[m] of the tile.
    std::vector<size_t> first(g + 1, 0);
    for (size_t m = 0; m < g; ++m) first[m + 1] = first[m] + (tile.paths ? tile.paths[m] : n);
    const size_t full = task.light_count / kLanes * kLanes;
    for (size_t l0 = 0; l0 < task.light_count; l0 += kLanes) {
        const uint32_t* lights = task.order + l0;
        const int count = l0 < full ? kLanes : static_cast<int>(task.light_count - l0);
        scratch.values.assign(first[g] * stride, 0.0f);
        for (size_t m = 0; m < g; ++m) {
            const std::vector<PathVertex>& list = *tile.vertices[m];
            float* values = scratch.values.data() + first[m] * stride;
            if (count == kLanes) {
                connect_eight_lights(scene, context, list.data(), list.size(), task, lights, tile.members[m], values,
                                     rays);
            } else {
                for (int j = 0; j < count; ++j)
                    connect_one_light(scene, context, list.data(), list.size(), task, lights[j], tile.members[m],
                                      values, j, rays);
            }
        }
        for (size_t i = 0; i < g; ++i) {
            const size_t s = tile.members[i];
            if (s < task.sensor_begin || s >= task.sensor_end) continue;
            const ilp_sensor_desc& sensor = tile.sensors[s];
            PathSums sums[kLanes];
            sum_paths(tile, i, n, count, scratch.values.data(), scratch.shared, sums);
            for (int j = 0; j < count; ++j) {
                const float* light = task.lights + 3 * size_t(lights[j]);
                const float direct = direct_irradiance(scene.handle(), context, sensor.position, sensor.normal,
                                                       light, intensity_of(task, lights[j]), rays);
                write_entry(task, s, lights[j], direct, sums[j]);
                if (light_side_paths(task, lights[j]) > 0) {
                    // The light-side share of the first bounce (one-member tiles only): added
                    // like the exact direct term (the reported standard error covers the gather
                    // paths only).
                    double side[3] = {0, 0, 0};
                    rays += connect_light_samples(scene, sensor.position, sensor.normal,
                                                  task.light_samples[lights[j]], task.samples, task.light_paths,
                                                  side);
                    float* out = task.irradiance + 3 * (s - task.sensor_begin) + lights[j] * task.stride;
                    for (int c = 0; c < 3; ++c) out[c] += static_cast<float>(side[c]);
                }
            }
        }
    }
    return rays;
}

}  // namespace ilp::pathtrace
