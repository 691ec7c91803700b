// Ray/triangle and ray/box tests for shadow rays. OpenCL C 1.2, float32, no extensions.
//
// Contraction into FMAs would make the watertight test's edge functions differ between the
// two triangles sharing an edge, reopening the cracks the algorithm exists to close.
#pragma OPENCL FP_CONTRACT OFF

// Per-ray constants of the watertight test (Woop, Benthin & Wald, JCGT 2013): the axis of the
// largest direction component becomes z, and the ray is sheared onto +z. Edges shared by two
// triangles are then evaluated identically from both sides, so a ray through an edge or vertex
// hits at least one of them; a shadow ray cannot leak through a mesh seam.
typedef struct {
    uint kx, ky, kz;
    float ox, oy, oz;  // the origin, permuted
    float sx, sy, sz;  // shear constants Sx, Sy, Sz
} ShadowRay;

inline ShadowRay make_shadow_ray(float3 org, float3 dir) {
    ShadowRay r;
    float3 a = fabs(dir);
    uint kz = (a.x >= a.y) ? ((a.x >= a.z) ? 0u : 2u) : ((a.y >= a.z) ? 1u : 2u);
    uint kx = kz == 2u ? 0u : kz + 1u;
    uint ky = kx == 2u ? 0u : kx + 1u;
    float dz = (kz == 0u) ? dir.x : ((kz == 1u) ? dir.y : dir.z);
    // Keep the winding of the sheared triangle independent of the direction's sign.
    if (dz < 0.0f) {
        uint t = kx;
        kx = ky;
        ky = t;
    }
    float dx = (kx == 0u) ? dir.x : ((kx == 1u) ? dir.y : dir.z);
    float dy = (ky == 0u) ? dir.x : ((ky == 1u) ? dir.y : dir.z);
    r.kx = kx;
    r.ky = ky;
    r.kz = kz;
    r.ox = (kx == 0u) ? org.x : ((kx == 1u) ? org.y : org.z);
    r.oy = (ky == 0u) ? org.x : ((ky == 1u) ? org.y : org.z);
    r.oz = (kz == 0u) ? org.x : ((kz == 1u) ? org.y : org.z);
    r.sx = dx / dz;
    r.sy = dy / dz;
    r.sz = 1.0f / dz;
    return r;
}

// True when any of the four triangles of packet p (nine float4: v0.x v0.y v0.z v1.x ... v2.z,
// one triangle per lane) is hit at a ray parameter strictly inside (tmin, tmax). Points on an
// edge count as hits (inclusive test); degenerate triangles, the padding included, never hit.
// The ray's axis permutation is a per-ray offset into the packet, so the lanes stay SIMD.
inline bool hit_packet(const ShadowRay* r, __global const float4* p, float tmin, float tmax) {
    const float4 ox = (float4)(r->ox), oy = (float4)(r->oy), oz = (float4)(r->oz);
    float4 Az = p[r->kz] - oz, Bz = p[3u + r->kz] - oz, Cz = p[6u + r->kz] - oz;
    float4 Ax = (p[r->kx] - ox) - r->sx * Az, Ay = (p[r->ky] - oy) - r->sy * Az;
    float4 Bx = (p[3u + r->kx] - ox) - r->sx * Bz, By = (p[3u + r->ky] - oy) - r->sy * Bz;
    float4 Cx = (p[6u + r->kx] - ox) - r->sx * Cz, Cy = (p[6u + r->ky] - oy) - r->sy * Cz;
    float4 U = Cx * By - Cy * Bx;
    float4 V = Ax * Cy - Ay * Cx;
    float4 W = Bx * Ay - By * Ax;
    int4 negative = (U < 0.0f) | (V < 0.0f) | (W < 0.0f);
    int4 positive = (U > 0.0f) | (V > 0.0f) | (W > 0.0f);
    int4 inside = ~(negative & positive);
    if (!any(inside)) return false;  // most packets a ray meets miss on the edges: skip T
    float4 det = U + V + W;
    float4 T = U * (r->sz * Az) + V * (r->sz * Bz) + W * (r->sz * Cz);
    // Compare T/det against the interval without dividing: flip signs so that det > 0.
    int4 flip = det < 0.0f;
    det = select(det, -det, flip);
    T = select(T, -T, flip);
    int4 hit = inside & (det != 0.0f) & (T > tmin * det) & (T < tmax * det);
    return any(hit);
}

// Slab test against [lo, hi] for parameters in [tmin, tmax]. idir has no zero components (see
// safe_inverse), so no 0 * inf NaN can appear. The far distance is widened by 2 ulp-scale
// factors (Ize 2013) so that rounding never culls a box the ray grazes.
inline bool hit_box(float3 lo, float3 hi, float3 org, float3 idir, float tmin, float tmax) {
    float3 t0 = (lo - org) * idir;
    float3 t1 = (hi - org) * idir;
    float3 tn = fmin(t0, t1);
    float3 tf = fmax(t0, t1);
    float enter = fmax(fmax(tn.x, tn.y), fmax(tn.z, tmin));
    float leave = fmin(fmin(tf.x, tf.y), fmin(tf.z, tmax)) * 1.00000024f;
    return enter <= leave;
}

inline float3 safe_inverse(float3 d) {
    const float tiny = 1e-30f;
    float3 s = (float3)(fabs(d.x) > tiny ? d.x : copysign(tiny, d.x),
                        fabs(d.y) > tiny ? d.y : copysign(tiny, d.y),
                        fabs(d.z) > tiny ? d.z : copysign(tiny, d.z));
    return 1.0f / s;
}
