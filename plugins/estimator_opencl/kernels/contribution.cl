// One work-item per tile of 8 sensors x 8 lights of a block: the unit-flux direct irradiance
//   E = I * max(0, n . w) / d^2 * V
// with V from a shadow ray from the sensor toward the light over (tnear, d * (1 - 1e-4)), the
// same segment convention as estimator_direct, and I the light's intensity per unit flux toward
// the sensor: 1/(4 pi), or (emission_on) its emission profile, bilinear in (gamma, C) exactly as
// the SDK's EmissionProfiles::toward (ilp/plugin_emission.hpp). Dimension 0 runs over the block's
// sensors in Morton order of their positions (`order`: indices from sensor_first), 8 consecutive
// ones per work-item, so that a tile's rays start close together: coherent rays. Dimension 1 runs
// over the launch's lights in Morton order too, 8 per work-item. `out` holds one value per pair in
// that launch order, [light][sensor position], so that a work-item's stores are contiguous (the
// host puts them into its block's rows and columns, and into all three channels). A work-item
// traces its 64 rays light by light: the eight rays toward a light are set up together in float8
// lanes (make_shadow_rays8), then, in `contribution`, traced one by one: each ray first tries the
// occluder of the ray before it (the neighbouring sensor toward the same light) and the occluder
// of its own sensor toward the light before (ShadowCache, bvh_occlusion.cl), which changes no
// result, only how soon an occluded ray is known to be. `contribution_packet` (below) traces the
// eight together as one packet instead; the host picks one (traversal=).

// Sensors and lights per work-item (kSensorsPerItem, kLightsPerItem in opencl_estimator.cpp).
#define ILP_SENSORS_PER_ITEM 8u
#define ILP_LIGHTS_PER_ITEM 8u
#if ILP_SENSORS_PER_ITEM != 8
#error "a tile's sensors are the eight lanes of make_shadow_rays8"
#endif
#define ILP_INV_4PI 0.0795774715459476678f
#define ILP_TFAR_SCALE (1.0f - 1e-4f)
#define ILP_DEGREES 57.2957795130823209f

// i with axis[i] <= x <= axis[i + 1] (upper bound, clamped to the table) and the weight of i + 1.
__attribute__((always_inline)) inline void profile_bracket(__global const float* axis, uint n, float x, uint* i, float* t) {
    uint lo = 0u, hi = n;
    while (lo < hi) {
        uint mid = (lo + hi) / 2u;
        if (axis[mid] > x) hi = mid;
        else lo = mid + 1u;
    }
    uint h = lo;
    if (h == 0u) h = 1u;
    if (h >= n) h = n - 1u;
    *i = h - 1u;
    float span = axis[h] - axis[h - 1u];
    *t = span > 0.0f ? clamp((x - axis[h - 1u]) / span, 0.0f, 1.0f) : 0.0f;
}

// Intensity per unit flux of profile p toward the unit direction d leaving the light, in the
// frame (nadir, c0), as the SDK's EmissionProfiles::toward computes it. header: 10 uints per
// profile, offsets into data: gamma, gamma count, C, C count, intensity, rotational (1 when every
// C plane is the same), cos(gamma), sin(gamma), interval widths (radians), and the first
// interval to try per bin of cos(gamma) (ILP_Z_BINS + 1 bins over [-1, 1], stored as floats).
#define ILP_Z_BINS 512
__attribute__((always_inline)) inline float profile_toward(__global const uint* header, __global const float* data, uint p, float3 d,
                     float3 nadir, float3 c0) {
    __global const uint* h = header + 10u * p;
    uint gn = h[1], co = h[2], cn = h[3], io = h[4], rotational = h[5];
    __global const float* cg = data + h[6];
    __global const float* sg = data + h[7];
    __global const float* width = data + h[8];
    __global const float* z_start = data + h[9];
    float3 c90 = cross(c0, nadir);
    float z = dot(d, nadir);
    float x = dot(d, c0), y = dot(d, c90);
    float rho = sqrt(x * x + y * y);
    // gamma's interval by its cosine; the offset into it from the sine of the angle difference.
    float zb = clamp((1.0f - z) * (0.5f * (float)ILP_Z_BINS), 0.0f, (float)ILP_Z_BINS);
    uint ig = (uint)z_start[(uint)zb];
    uint last = gn - 2u;
    while (ig < last && cg[ig + 1u] >= z) ++ig;
    __global const float* i0 = data + io;
    float tg = 0.0f;
    if (!(rotational != 0u && i0[ig] == i0[ig + 1u])) {
        float s = rho * cg[ig] - z * sg[ig];
        float w = width[ig];
        float delta;
        if (w <= 0.25f && s <= 0.25f) {
            float s2 = s * s;
            delta = s * (1.0f + s2 * (1.0f / 6.0f + s2 * (3.0f / 40.0f + s2 * (5.0f / 112.0f))));
        } else {
            delta = atan2(s, z * cg[ig] + rho * sg[ig]);
        }
        tg = clamp(delta / w, 0.0f, 1.0f);
    }
    if (rotational != 0u) return i0[ig] + tg * (i0[ig + 1u] - i0[ig]);
    float c = (x == 0.0f && y == 0.0f) ? 0.0f : atan2(y, x) * ILP_DEGREES;
    if (c < 0.0f) c += 360.0f;
    uint ic;
    float tc;
    profile_bracket(data + co, cn, c, &ic, &tc);
    __global const float* r0 = i0 + ic * gn;
    __global const float* r1 = r0 + gn;
    float a = r0[ig] + tg * (r0[ig + 1u] - r0[ig]);
    float b = r1[ig] + tg * (r1[ig + 1u] - r1[ig]);
    return a + tc * (b - a);
}

// A work-item's tile: the block's sensors at positions [first, first + m) of `order`, one per
// lane (lanes past m repeat the last one), and the launch's lights [l0, l1).
typedef struct {
    uint first, m, l0, l1;
    float sp[3][ILP_SENSORS_PER_ITEM];  // positions [axis][lane]
    float8 px, py, pz, nx, ny, nz;      // positions and normals as lanes
} Tile;

// This work-item's tile (get_global_id: 0 over the sensors, 1 over the lights); false when it
// has no sensor or no light.
__attribute__((always_inline)) inline bool tile_of(Tile* t, __global const float4* sensors,
                                                   __global const uint* order, uint sensor_first,
                                                   uint sensor_count, uint light_count) {
    t->first = (uint)get_global_id(0) * ILP_SENSORS_PER_ITEM;
    t->l0 = (uint)get_global_id(1) * ILP_LIGHTS_PER_ITEM;
    if (t->l0 >= light_count || t->first >= sensor_count) return false;
    t->m = min(t->first + ILP_SENSORS_PER_ITEM, sensor_count) - t->first;
    t->l1 = min(t->l0 + ILP_LIGHTS_PER_ITEM, light_count);
    float sn[3][ILP_SENSORS_PER_ITEM];
    for (uint k = 0u; k < ILP_SENSORS_PER_ITEM; ++k) {
        uint s = order[t->first + min(k, t->m - 1u)];
        float4 p = sensors[2u * (sensor_first + s)], n = sensors[2u * (sensor_first + s) + 1u];
        t->sp[0][k] = p.x;
        t->sp[1][k] = p.y;
        t->sp[2][k] = p.z;
        sn[0][k] = n.x;
        sn[1][k] = n.y;
        sn[2][k] = n.z;
    }
    t->px = vload8(0, t->sp[0]);
    t->py = vload8(0, t->sp[1]);
    t->pz = vload8(0, t->sp[2]);
    t->nx = vload8(0, sn[0]);
    t->ny = vload8(0, sn[1]);
    t->nz = vload8(0, sn[2]);
    return true;
}

// A tile's eight rays toward one light, lane by lane with the operations a single ray uses:
// w = q - p, n . w and w . w as dot() sums them ((x + y) + z), d = sqrt(w . w), the direction
// w / d. aim_at sets w and n . w; aim_length, for a light some lane faces, the rest.
typedef struct {
    float8 wx, wy, wz, ndw, d2, d, dx, dy, dz;
} Aim8;

__attribute__((always_inline)) inline void aim_at(Aim8* a, const Tile* t, float3 q) {
    a->wx = (float8)(q.x) - t->px;
    a->wy = (float8)(q.y) - t->py;
    a->wz = (float8)(q.z) - t->pz;
    a->ndw = (t->nx * a->wx + t->ny * a->wy) + t->nz * a->wz;
}

__attribute__((always_inline)) inline void aim_length(Aim8* a) {
    a->d2 = (a->wx * a->wx + a->wy * a->wy) + a->wz * a->wz;
    a->d = sqrt(a->d2);
    a->dx = a->wx / a->d;
    a->dy = a->wy / a->d;
    a->dz = a->wz / a->d;
}

__kernel void contribution(__global const nfloat* nodes, uint node_count,
                           __global const pfloat* tris,
                           __global const float4* sensors,  // position, normal per sensor
                           __global const uint* order,      // the block's sensors, spatially ordered
                           uint sensor_first, uint sensor_count,
                           __global const float4* lights,   // position (w unused: 0)
                           uint light_count,
                           float tnear,
                           __global float* out,               // [light][sensor], both in launch order
                           uint emission_on,
                           __global const float4* frames,     // per light: (nadir, profile or -1), (c0, 0)
                           __global const uint* profile_header,
                           __global const float* profile_data) {
    Tile t;  // the tile's sensors, the same for all its lights: lane k is sensor first + k
    if (!tile_of(&t, sensors, order, sensor_first, sensor_count, light_count)) return;
    const uint first = t.first, m = t.m;
    ShadowCache by_sensor[ILP_SENSORS_PER_ITEM];  // each sensor's occluder toward the light before
    for (uint k = 0u; k < ILP_SENSORS_PER_ITEM; ++k) by_sensor[k].packet = ILP_NO_PACKET;
    for (uint l = t.l0; l < t.l1; ++l) {
        const float3 q = lights[l].xyz;
        __global float* row = out + (size_t)l * sensor_count + first;
        Aim8 a;
        aim_at(&a, &t, q);
        if (!any(a.ndw > 0.0f)) {  // back-facing pairs (and lights in the sensor's plane) are exactly 0
            for (uint k = 0u; k < m; ++k) row[k] = 0.0f;
            continue;
        }
        aim_length(&a);
        ShadowRays8 rays;
        make_shadow_rays8(&rays, t.px, t.py, t.pz, a.dx, a.dy, a.dz);
        float n_dot_w[ILP_SENSORS_PER_ITEM], tmax[ILP_SENSORS_PER_ITEM], dist[ILP_SENSORS_PER_ITEM],
            denominator[ILP_SENSORS_PER_ITEM];
        vstore8(a.ndw, 0, n_dot_w);
        vstore8(a.d * ILP_TFAR_SCALE, 0, tmax);
        vstore8(a.d, 0, dist);
        vstore8(a.d2 * a.d, 0, denominator);
        ShadowCache cache;  // the occluder of the ray before, from the neighbouring sensor
        cache.packet = ILP_NO_PACKET;
        for (uint k = 0u; k < m; ++k) {
            float e = 0.0f;
            if (n_dot_w[k] > 0.0f) {
                const ShadowRay ray = shadow_ray_of(&rays, k);
                const float3 p = (float3)(t.sp[0][k], t.sp[1][k], t.sp[2][k]);
                const float3 idir = (float3)(rays.ix[k], rays.iy[k], rays.iz[k]);
                if (!occluded(nodes, node_count, tris, &ray, p, idir, tnear, tmax[k], &cache, &by_sensor[k])) {
                    float intensity = ILP_INV_4PI;
                    if (emission_on != 0u) {
                        float4 f0 = frames[2u * l], f1 = frames[2u * l + 1u];
                        if (f0.w >= 0.0f)
                            intensity = profile_toward(profile_header, profile_data, (uint)f0.w, -(q - p) / dist[k],
                                                       f0.xyz, f1.xyz);
                    }
                    e = intensity * n_dot_w[k] / denominator[k];
                }
            }
            row[k] = e;
        }
    }
}

// The same entries as `contribution`, tile by tile, with each tile's eight rays toward a light
// traced together as one packet (occluded8, bvh_packet.cl) instead of one by one: for CPU
// devices, where a work-item's vector lanes are SIMD lanes (traversal=packet, or auto on small
// scenes). Lanes past the tile's last sensor and back-facing pairs start out of the packet. Each
// entry is computed from its lane's values with the single-ray kernel's scalar expression.
__kernel void contribution_packet(__global const float* nodes, uint node_count,
                                  __global const float* tris,
                                  __global const float4* sensors,
                                  __global const uint* order,
                                  uint sensor_first, uint sensor_count,
                                  __global const float4* lights,
                                  uint light_count,
                                  float tnear,
                                  __global float* out,
                                  uint emission_on,
                                  __global const float4* frames,
                                  __global const uint* profile_header,
                                  __global const float* profile_data) {
    Tile t;
    if (!tile_of(&t, sensors, order, sensor_first, sensor_count, light_count)) return;
    const uint first = t.first, m = t.m;
    const int8 in_tile = (int8)(0, 1, 2, 3, 4, 5, 6, 7) < (int8)((int)m);
    ShadowCache cache;  // the leaf that last blocked a lane of this tile (occluded8)
    cache.packet = ILP_NO_PACKET;
    for (uint l = t.l0; l < t.l1; ++l) {
        const float3 q = lights[l].xyz;
        __global float* row = out + (size_t)l * sensor_count + first;
        Aim8 a;
        aim_at(&a, &t, q);
        const int8 front = in_tile & (a.ndw > 0.0f);
        if (!any(front)) {
            for (uint k = 0u; k < m; ++k) row[k] = 0.0f;
            continue;
        }
        aim_length(&a);
        ShadowPacket8 rays;
        make_shadow_packet8(&rays, t.px, t.py, t.pz, a.dx, a.dy, a.dz);
        const int8 lit = front & ~occluded8(nodes, node_count, tris, &rays, tnear, a.d * ILP_TFAR_SCALE, front, &cache);
        int lit_lane[ILP_SENSORS_PER_ITEM];
        float n_dot_w[ILP_SENSORS_PER_ITEM], dist[ILP_SENSORS_PER_ITEM], denominator[ILP_SENSORS_PER_ITEM];
        vstore8(lit, 0, lit_lane);
        vstore8(a.ndw, 0, n_dot_w);
        vstore8(a.d, 0, dist);
        vstore8(a.d2 * a.d, 0, denominator);
        // Lane by lane, as `contribution` does (a scalar and a vector division need not round
        // alike where the build leaves division's accuracy to the device).
        float4 f0 = (float4)(0.0f, 0.0f, 0.0f, -1.0f), f1 = (float4)(0.0f);
        if (emission_on != 0u) {  // without profiles `frames` is a placeholder: never read
            f0 = frames[2u * l];
            f1 = frames[2u * l + 1u];
        }
        const bool profiled = f0.w >= 0.0f;
        for (uint k = 0u; k < m; ++k) {
            float e = 0.0f;
            if (lit_lane[k] != 0) {
                float intensity = ILP_INV_4PI;
                if (profiled) {
                    const float3 p = (float3)(t.sp[0][k], t.sp[1][k], t.sp[2][k]);
                    intensity = profile_toward(profile_header, profile_data, (uint)f0.w, -(q - p) / dist[k], f0.xyz,
                                               f1.xyz);
                }
                e = intensity * n_dot_w[k] / denominator[k];
            }
            row[k] = e;
        }
    }
}
