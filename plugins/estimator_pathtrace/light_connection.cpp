#include "light_connection.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ilp::pathtrace {
namespace {

constexpr float kInv4Pi = 0.0795774715459476678844f;  // intensity of a unit-flux isotropic light
// Shadow rays stop just short of the light so a light lying on a surface is not self-occluded.
constexpr float kShadowShorten = 1.0f - 1e-4f;
// The sensor's shadow ray starts this far out, as estimator_direct's does; path vertices are
// already offset off their surface and start at 0. (kSensorTnear is estimator_direct's kTNear.)
constexpr float kSensorTnear = 1e-5f;

// estimator_direct's formula and operation order, E = 1/(4 pi) * max(0, n.w) / d^2 * V, so that
// bounces=0 reproduces it to float precision.
float direct_irradiance(RTCScene scene, RTCIntersectContext& context, const float p[3],
                        const float n[3], const float* light, uint64_t& rays) {
    const float wx = light[0] - p[0], wy = light[1] - p[1], wz = light[2] - p[2];
    const float n_dot_w = n[0] * wx + n[1] * wy + n[2] * wz;
    if (!(n_dot_w > 0.0f)) return 0.0f;  // back side, or light in the sensor's plane
    const float d2 = wx * wx + wy * wy + wz * wz;
    const float d = std::sqrt(d2);
    RTCRay ray;
    ray.org_x = p[0];
    ray.org_y = p[1];
    ray.org_z = p[2];
    ray.dir_x = wx / d;
    ray.dir_y = wy / d;
    ray.dir_z = wz / d;
    ray.tnear = kSensorTnear;
    ray.tfar = d * kShadowShorten;
    ray.time = 0.0f;
    ray.mask = 0xFFFFFFFFu;
    ray.id = 0;
    ray.flags = 0;
    ++rays;
    rtcOccluded1(scene, &context, &ray);
    if (ray.tfar < 0.0f) return 0.0f;  // Embree marks an occluded ray with tfar = -inf
    return kInv4Pi * n_dot_w / (d2 * d);
}

constexpr int kLanes = 8;

}  // namespace

uint64_t connect_sensor(const EmbreeScene& scene, const ilp_sensor_desc& sensor,
                        const PathVertex* vertices, size_t vertex_count, const ConnectionTask& task) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    // Left incoherent: RTC_INTERSECT_CONTEXT_FLAG_COHERENT measured 15-20 % slower here.
    uint64_t rays = 0;
    const double n = task.samples;

    for (size_t l0 = 0; l0 < task.light_count; l0 += kLanes) {
        const int lanes = static_cast<int>(std::min<size_t>(kLanes, task.light_count - l0));
        // Per-light sums over paths of the path value and of its square, per channel. Each entry
        // is accumulated in path order whatever lane its light sits in, so the result does not
        // depend on how the host tiles lights into blocks.
        double sum[kLanes][3] = {}, sum2[kLanes][3] = {};
        float path_value[kLanes][3] = {};
        uint32_t current_path = vertex_count ? vertices[0].path : 0;
        auto flush = [&] {
            for (int j = 0; j < lanes; ++j)
                for (int c = 0; c < 3; ++c) {
                    double v = path_value[j][c];
                    sum[j][c] += v;
                    sum2[j][c] += v * v;
                    path_value[j][c] = 0.0f;
                }
        };
        for (size_t i = 0; i < vertex_count; ++i) {
            const PathVertex& v = vertices[i];
            if (v.path != current_path) {
                flush();
                current_path = v.path;
            }
            alignas(32) int valid[kLanes];
            alignas(32) RTCRay8 packet;
            float weight[kLanes];
            bool any = false;
            for (int j = 0; j < kLanes; ++j) {
                valid[j] = 0;
                packet.org_x[j] = v.position[0];
                packet.org_y[j] = v.position[1];
                packet.org_z[j] = v.position[2];
                packet.dir_x[j] = 0.0f;
                packet.dir_y[j] = 0.0f;
                packet.dir_z[j] = 1.0f;
                packet.tnear[j] = 0.0f;
                packet.tfar[j] = 0.0f;
                packet.time[j] = 0.0f;
                packet.mask[j] = 0xFFFFFFFFu;
                packet.id[j] = 0;
                packet.flags[j] = 0;
                weight[j] = 0.0f;
                if (j >= lanes) continue;
                const float* light = task.lights + 3 * size_t(task.order[l0 + j]);
                float dx = light[0] - v.position[0], dy = light[1] - v.position[1],
                      dz = light[2] - v.position[2];
                float d2 = dx * dx + dy * dy + dz * dz;
                if (!(d2 > 0.0f)) continue;
                float d = std::sqrt(d2);
                float cosine = (v.normal[0] * dx + v.normal[1] * dy + v.normal[2] * dz) / d;
                if (!(cosine > 0.0f)) continue;
                valid[j] = -1;
                any = true;
                packet.dir_x[j] = dx / d;
                packet.dir_y[j] = dy / d;
                packet.dir_z[j] = dz / d;
                packet.tfar[j] = d * kShadowShorten;
                weight[j] = kInv4Pi * cosine / std::fmax(d2, task.min_distance2);
            }
            if (!any) continue;
            // Packets of 8 measured 1.1-1.4x faster than rtcOccluded1 on the shared scenes,
            // once lights are spatially sorted (bench_pathtrace).
            rtcOccluded8(valid, scene.handle(), &context, &packet);
            for (int j = 0; j < lanes; ++j) {
                if (!valid[j]) continue;
                ++rays;
                if (packet.tfar[j] < 0.0f) continue;
                for (int c = 0; c < 3; ++c) path_value[j][c] += v.throughput[c] * weight[j];
            }
        }
        flush();

        for (int j = 0; j < lanes; ++j) {
            const size_t l = task.order[l0 + j];
            float direct = direct_irradiance(scene.handle(), context, sensor.position, sensor.normal,
                                             task.lights + 3 * l, rays);
            float* out = task.irradiance + l * task.stride;
            float* err = task.std_error ? task.std_error + l * task.stride : nullptr;
            for (int c = 0; c < 3; ++c) {
                double mean = sum[j][c] / n;
                out[c] = direct + static_cast<float>(mean);
                if (err) {
                    // Standard error of the mean over the N paths; the direct term is exact.
                    // With one path the spread cannot be estimated, so the estimate itself is
                    // reported (a 100 % relative error) rather than a false zero.
                    if (task.samples > 1) {
                        double var = (sum2[j][c] - sum[j][c] * mean) / (n - 1.0);
                        err[c] = static_cast<float>(std::sqrt(std::fmax(var, 0.0) / n));
                    } else {
                        err[c] = static_cast<float>(std::fabs(mean));
                    }
                }
            }
        }
    }
    return rays;
}

}  // namespace ilp::pathtrace
