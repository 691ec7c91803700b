#include "light_paths.hpp"

#include <cmath>
#include <cstring>
#include <limits>

#include "sampling.hpp"

namespace ilp::pathtrace {

namespace {

constexpr float kLightPi = 3.14159265358979323846f;
constexpr float kLightInv4Pi = 0.0795774715459476678844f;

}  // namespace

uint64_t light_position_key(const float p[3]) {
    uint32_t b[3];
    std::memcpy(b, p, sizeof b);
    return splitmix64(uint64_t(b[0]) ^ splitmix64(uint64_t(b[1]) ^ splitmix64(uint64_t(b[2]))));
}

void trace_light_paths(const EmbreeScene& scene, const float light[3], uint64_t seed, uint32_t count,
                       std::vector<LightSample>& out) {
    out.clear();
    Pcg32 rng(seed ^ 0x6C69676874ull, light_position_key(light));
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    const float offset = scene.surface_offset();
    // Stratified directions: a sqrt(M) x sqrt(M) grid over (z, phi) where M is a square.
    uint32_t side = static_cast<uint32_t>(std::sqrt(double(count)));
    if (side * side != count) side = 0;
    for (uint32_t m = 0; m < count; ++m) {
        float u1 = rng.uniform(), u2 = rng.uniform();
        if (side > 0) {
            u1 = (float(m % side) + u1) / float(side);
            u2 = (float(m / side) + u2) / float(side);
        }
        const float z = 1.0f - 2.0f * u1, r = std::sqrt(std::fmax(0.0f, 1.0f - z * z));
        const float phi = 2.0f * kLightPi * u2;
        const float dir[3] = {r * std::cos(phi), r * std::sin(phi), z};
        const embree::Hit hit = embree::closest_hit(scene.handle(), context, light, dir);
        if (!hit.found) continue;
        Float3 n = scene.normal(hit.triangle);
        float cosine = n[0] * dir[0] + n[1] * dir[1] + n[2] * dir[2];
        if (cosine > 0.0f) n = {-n[0], -n[1], -n[2]};
        cosine = std::fabs(cosine);
        const Float3& albedo = scene.albedo(hit.triangle);
        const float t = hit.t;
        if (!(cosine > 0.0f) || !(t > 0.0f) || (albedo[0] == 0.0f && albedo[1] == 0.0f && albedo[2] == 0.0f))
            continue;
        LightSample s;
        for (int c = 0; c < 3; ++c) {
            s.position[c] = light[c] + t * dir[c] + offset * n[c];
            s.normal[c] = n[c];
            s.albedo[c] = albedo[c];
        }
        s.light_pdf = kLightInv4Pi * cosine / (t * t);
        out.push_back(s);
    }
}

uint64_t connect_light_samples(const EmbreeScene& scene, const float sp[3], const float sn[3],
                               const std::vector<LightSample>& samples, uint32_t gather_paths, uint32_t light_paths,
                               double out[3]) {
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    uint64_t rays = 0;
    const double n_paths = gather_paths, m_paths = light_paths;
    for (const LightSample& y : samples) {
        const float dx = y.position[0] - sp[0], dy = y.position[1] - sp[1], dz = y.position[2] - sp[2];
        const float r2 = dx * dx + dy * dy + dz * dz;
        if (!(r2 > 0.0f)) continue;
        const float r = std::sqrt(r2);
        const float cos_s = (sn[0] * dx + sn[1] * dy + sn[2] * dz) / r;
        const float cos_y = -(y.normal[0] * dx + y.normal[1] * dy + y.normal[2] * dz) / r;
        if (!(cos_s > 0.0f) || !(cos_y > 0.0f)) continue;
        if (!unoccluded(scene.handle(), context, sp, dx / r, dy / r, dz / r, 1e-5f, r * (1.0f - 1e-4f), rays)) continue;
        const double ps = double(cos_s) * cos_y / (double(kLightPi) * r2), pl = y.light_pdf;
        const double w = ps * pl / (n_paths * ps + m_paths * pl);
        for (int c = 0; c < 3; ++c) out[c] += double(y.albedo[c]) * w;
    }
    return rays;
}

}  // namespace ilp::pathtrace
