#include "gather_paths.hpp"

#include <cmath>
#include <limits>

#include "ilp/plugin.hpp"
#include "low_discrepancy.hpp"
#include "sampling.hpp"

namespace ilp::pathtrace {

void trace_gather_paths(const EmbreeScene& scene, const ilp_sensor_desc& sensor, size_t index,
                        const GatherSettings& settings, std::vector<PathVertex>& out) {
    if (settings.bounces == 0) return;
    if (settings.bounces > kMaxBounces)
        throw plugin::Failure(ILP_STATUS_INVALID_ARGUMENT, "bounces above the maximum");
    Pcg32 rng(settings.seed, index);
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    const float offset = scene.surface_offset();
    Float3 sensor_normal{sensor.normal[0], sensor.normal[1], sensor.normal[2]};
    const uint64_t scramble = splitmix64(settings.seed) ^ splitmix64(0x5343u + uint64_t(index));

    for (uint32_t p = 0; p < settings.samples; ++p) {
        Float3 origin{sensor.position[0], sensor.position[1], sensor.position[2]};
        Float3 normal = sensor_normal;
        float throughput[3] = {1.0f, 1.0f, 1.0f};
        // Every path draws all its numbers up front, so that where a path ends never shifts the
        // stream seen by later paths.
        float u[2 * kMaxBounces];
        for (uint32_t k = 0; k < 2 * settings.bounces; ++k) u[k] = rng.uniform();
        if (settings.low_discrepancy) scrambled_sobol_2d(p, scramble, u[0], u[1]);
        for (uint32_t k = 0; k < settings.bounces; ++k) {
            Float3 dir = sample_cosine_hemisphere(normal, u[2 * k], u[2 * k + 1]);
            const embree::Hit hit = embree::closest_hit(scene.handle(), context, origin.data(), dir.data());
            // Escaped into the void: no more light can come along this path.
            if (!hit.found) break;
            Float3 n = scene.normal(hit.triangle);
            // Both sides of every triangle reflect; the side that counts is the one the path
            // arrived from, whatever the winding.
            if (n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2] > 0.0f) n = {-n[0], -n[1], -n[2]};
            const Float3& albedo = scene.albedo(hit.triangle);
            for (int c = 0; c < 3; ++c) throughput[c] *= albedo[c];
            bool dead = (n[0] == 0.0f && n[1] == 0.0f && n[2] == 0.0f) ||
                        (throughput[0] == 0.0f && throughput[1] == 0.0f && throughput[2] == 0.0f);
            if (dead) break;
            float t = hit.t;
            PathVertex v;
            for (int c = 0; c < 3; ++c) {
                v.position[c] = origin[c] + t * dir[c] + offset * n[c];
                v.normal[c] = n[c];
                v.throughput[c] = throughput[c];
            }
            v.path = p;
            v.depth = k;
            v.pdf = 0.0f;
            // `normal` is still the previous point's (the sensor's for the first vertex).
            const float cos_s = normal[0] * dir[0] + normal[1] * dir[1] + normal[2] * dir[2];
            const float cos_y = -(n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2]);
            if (cos_s > 0.0f && cos_y > 0.0f && t > 0.0f)
                v.pdf = cos_s * cos_y / (3.14159265358979323846f * t * t);
            out.push_back(v);
            origin = {v.position[0], v.position[1], v.position[2]};
            normal = n;
        }
    }
}

}  // namespace ilp::pathtrace
