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
__attribute__((always_inline)) inline float8 safe_inverse_operand8(float8 d) {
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

// The same eight rays as vectors, one ray per lane, for the packet traversal (occluded8 in
// bvh_packet.cl): the permutation and shear per lane, the origin both permuted (o*, the
// watertight test) and as given (p*, the slab tests), and the inverse direction.
typedef struct {
    int8 kx, ky, kz;
    float8 ox, oy, oz, sx, sy, sz;
    float8 px, py, pz;
    float8 ix, iy, iz;
} ShadowPacket8;

__attribute__((always_inline)) inline void make_shadow_packet8(ShadowPacket8* r, float8 px, float8 py, float8 pz, float8 dx, float8 dy,
                                float8 dz) {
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
    r->kx = kx;
    r->ky = ky;
    r->kz = kz;
    r->ox = ILP_PICK8(kx, px, py, pz);
    r->oy = ILP_PICK8(ky, px, py, pz);
    r->oz = ILP_PICK8(kz, px, py, pz);
    r->sx = dxk / dzk;
    r->sy = dyk / dzk;
    r->sz = 1.0f / dzk;
    r->px = px;
    r->py = py;
    r->pz = pz;
    r->ix = 1.0f / safe_inverse_operand8(dx);
    r->iy = 1.0f / safe_inverse_operand8(dy);
    r->iz = 1.0f / safe_inverse_operand8(dz);
}

__attribute__((always_inline)) inline void make_shadow_rays8(ShadowRays8* r, float8 px, float8 py, float8 pz, float8 dx, float8 dy, float8 dz) {
    ShadowPacket8 v;
    make_shadow_packet8(&v, px, py, pz, dx, dy, dz);
    vstore8(as_uint8(v.kx), 0, r->kx);
    vstore8(as_uint8(v.ky), 0, r->ky);
    vstore8(as_uint8(v.kz), 0, r->kz);
    vstore8(v.ox, 0, r->ox);
    vstore8(v.oy, 0, r->oy);
    vstore8(v.oz, 0, r->oz);
    vstore8(v.sx, 0, r->sx);
    vstore8(v.sy, 0, r->sy);
    vstore8(v.sz, 0, r->sz);
    vstore8(v.ix, 0, r->ix);
    vstore8(v.iy, 0, r->iy);
    vstore8(v.iz, 0, r->iz);
}

// Lanes of the packet that hit the triangle (a, b, c) strictly inside (tmin, tmax): per lane,
// the operations hit_packet applies to one triangle lane for one ray, in the same order, so each
// lane decides as the single-ray test does.
__attribute__((always_inline)) inline int8 hit_triangle8(const ShadowPacket8* r, float a0, float a1, float a2, float b0, float b1, float b2,
                          float c0, float c1, float c2, float tmin, float8 tmax) {
    const float8 Az = ILP_PICK8(r->kz, (float8)(a0), (float8)(a1), (float8)(a2)) - r->oz;
    const float8 Bz = ILP_PICK8(r->kz, (float8)(b0), (float8)(b1), (float8)(b2)) - r->oz;
    const float8 Cz = ILP_PICK8(r->kz, (float8)(c0), (float8)(c1), (float8)(c2)) - r->oz;
    const float8 Ax = (ILP_PICK8(r->kx, (float8)(a0), (float8)(a1), (float8)(a2)) - r->ox) - r->sx * Az;
    const float8 Ay = (ILP_PICK8(r->ky, (float8)(a0), (float8)(a1), (float8)(a2)) - r->oy) - r->sy * Az;
    const float8 Bx = (ILP_PICK8(r->kx, (float8)(b0), (float8)(b1), (float8)(b2)) - r->ox) - r->sx * Bz;
    const float8 By = (ILP_PICK8(r->ky, (float8)(b0), (float8)(b1), (float8)(b2)) - r->oy) - r->sy * Bz;
    const float8 Cx = (ILP_PICK8(r->kx, (float8)(c0), (float8)(c1), (float8)(c2)) - r->ox) - r->sx * Cz;
    const float8 Cy = (ILP_PICK8(r->ky, (float8)(c0), (float8)(c1), (float8)(c2)) - r->oy) - r->sy * Cz;
    const float8 U = Cx * By - Cy * Bx;
    const float8 V = Ax * Cy - Ay * Cx;
    const float8 W = Bx * Ay - By * Ax;
    const int8 negative = (U < 0.0f) | (V < 0.0f) | (W < 0.0f);
    const int8 positive = (U > 0.0f) | (V > 0.0f) | (W > 0.0f);
    const int8 inside = ~(negative & positive);
    if (!any(inside)) return (int8)(0);
    float8 det = U + V + W;
    float8 T = U * (r->sz * Az) + V * (r->sz * Bz) + W * (r->sz * Cz);
    const int8 flip = det < 0.0f;
    det = select(det, -det, flip);
    T = select(T, -T, flip);
    return inside & (det != 0.0f) & (T > tmin * det) & (T < tmax * det);
}

#undef ILP_PICK8

// Ray k of the eight.
__attribute__((always_inline)) inline ShadowRay shadow_ray_of(const ShadowRays8* r, uint k) {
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

// Vectors of ILP_PACKET_W lanes, one triangle per lane (ILP_PACKET_W comes from the host,
// equal to kPacketWidth in bvh_builder.hpp).
#if ILP_PACKET_W == 8
typedef float8 pfloat;
typedef int8 pint;
#elif ILP_PACKET_W == 4
typedef float4 pfloat;
typedef int4 pint;
#else
#error "ILP_PACKET_W must be 4 or 8"
#endif

// True when any of the triangles of packet p (nine vectors: v0.x v0.y v0.z v1.x ... v2.z, one
// triangle per lane) is hit at a ray parameter strictly inside (tmin, tmax). Points on an edge
// count as hits (inclusive test); degenerate triangles, the padding included, never hit. The
// ray's axis permutation is a per-ray offset into the packet, so the lanes stay SIMD.
__attribute__((always_inline)) inline bool hit_packet(const ShadowRay* r, __global const pfloat* p, float tmin, float tmax) {
    const pfloat ox = (pfloat)(r->ox), oy = (pfloat)(r->oy), oz = (pfloat)(r->oz);
    pfloat Az = p[r->kz] - oz, Bz = p[3u + r->kz] - oz, Cz = p[6u + r->kz] - oz;
    pfloat Ax = (p[r->kx] - ox) - r->sx * Az, Ay = (p[r->ky] - oy) - r->sy * Az;
    pfloat Bx = (p[3u + r->kx] - ox) - r->sx * Bz, By = (p[3u + r->ky] - oy) - r->sy * Bz;
    pfloat Cx = (p[6u + r->kx] - ox) - r->sx * Cz, Cy = (p[6u + r->ky] - oy) - r->sy * Cz;
    pfloat U = Cx * By - Cy * Bx;
    pfloat V = Ax * Cy - Ay * Cx;
    pfloat W = Bx * Ay - By * Ax;
    pint negative = (U < 0.0f) | (V < 0.0f) | (W < 0.0f);
    pint positive = (U > 0.0f) | (V > 0.0f) | (W > 0.0f);
    pint inside = ~(negative & positive);
    if (!any(inside)) return false;  // most packets a ray meets miss on the edges: skip T
    pfloat det = U + V + W;
    pfloat T = U * (r->sz * Az) + V * (r->sz * Bz) + W * (r->sz * Cz);
    // Compare T/det against the interval without dividing: flip signs so that det > 0.
    pint flip = det < 0.0f;
    det = select(det, -det, flip);
    T = select(T, -T, flip);
    pint hit = inside & (det != 0.0f) & (T > tmin * det) & (T < tmax * det);
    return any(hit);
}

