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

// The divisor of an inverse direction: components below 1e-30 in magnitude become +-1e-30 (the
// sign kept), so the slab tests never see an infinite inverse and no 0 * inf NaN can appear.
inline float8 safe_inverse_operand8(float8 d) {
    const float8 tiny = (float8)(1e-30f);
    return select(copysign(tiny, d), d, fabs(d) > tiny);
}

// The constants of eight rays at once (one per lane: a tile's sensors toward one light), with
// their inverse directions for the slab tests (see safe_inverse_operand8). Every lane goes through
// the same float operations a ray set up alone would (selects, one correctly rounded division per
// value), so the values are the same bits; what is saved is the latency of a chain of divisions
// on each ray's critical path, paid once per eight rays (8-wide AVX lanes on PoCL's CPU device).
typedef struct {
    uint kx[8], ky[8], kz[8];
    float ox[8], oy[8], oz[8], sx[8], sy[8], sz[8];
    float ix[8], iy[8], iz[8];
} ShadowRays8;

#define ILP_PICK8(k, x, y, z) select(select((z), (y), (k) == 1), (x), (k) == 0)

inline void make_shadow_rays8(ShadowRays8* r, float8 px, float8 py, float8 pz, float8 dx, float8 dy, float8 dz) {
    const float8 ax = fabs(dx), ay = fabs(dy), az = fabs(dz);
    // kz: the axis of the largest component (ties to the lower axis).
    int8 kz = select(select((int8)(2), (int8)(1), ay >= az), select((int8)(2), (int8)(0), ax >= az), ax >= ay);
    int8 kx = select(kz + 1, (int8)(0), kz == 2);
    int8 ky = select(kx + 1, (int8)(0), kx == 2);
    const float8 dzk = ILP_PICK8(kz, dx, dy, dz);
    // Keep the winding of the sheared triangle independent of the direction's sign.
    const int8 flip = dzk < 0.0f;
    const int8 t = kx;
    kx = select(kx, ky, flip);
    ky = select(ky, t, flip);
    const float8 dxk = ILP_PICK8(kx, dx, dy, dz), dyk = ILP_PICK8(ky, dx, dy, dz);
    vstore8(as_uint8(kx), 0, r->kx);
    vstore8(as_uint8(ky), 0, r->ky);
    vstore8(as_uint8(kz), 0, r->kz);
    vstore8(ILP_PICK8(kx, px, py, pz), 0, r->ox);
    vstore8(ILP_PICK8(ky, px, py, pz), 0, r->oy);
    vstore8(ILP_PICK8(kz, px, py, pz), 0, r->oz);
    vstore8(dxk / dzk, 0, r->sx);
    vstore8(dyk / dzk, 0, r->sy);
    vstore8(1.0f / dzk, 0, r->sz);
    vstore8(1.0f / safe_inverse_operand8(dx), 0, r->ix);
    vstore8(1.0f / safe_inverse_operand8(dy), 0, r->iy);
    vstore8(1.0f / safe_inverse_operand8(dz), 0, r->iz);
}
#undef ILP_PICK8

// Ray k of the eight.
inline ShadowRay shadow_ray_of(const ShadowRays8* r, uint k) {
    ShadowRay ray;
    ray.kx = r->kx[k];
    ray.ky = r->ky[k];
    ray.kz = r->kz[k];
    ray.ox = r->ox[k];
    ray.oy = r->oy[k];
    ray.oz = r->oz[k];
    ray.sx = r->sx[k];
    ray.sy = r->sy[k];
    ray.sz = r->sz[k];
    return ray;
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

// Slab test against [lo, hi] for parameters in [tmin, tmax]. idir has no infinite components
// (see safe_inverse_operand8), so no 0 * inf NaN can appear. The far distance is widened by 2 ulp-scale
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

