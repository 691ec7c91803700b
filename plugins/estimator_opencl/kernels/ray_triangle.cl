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
    float3 org;
    uint4 perm;   // (kx, ky, kz, 3): shuffle mask that permutes a vertex into ray space
    float3 shear; // (Sx, Sy, Sz)
} ShadowRay;

inline ShadowRay make_shadow_ray(float3 org, float3 dir) {
    ShadowRay r;
    r.org = org;
    float3 a = fabs(dir);
    uint kz = (a.x >= a.y) ? ((a.x >= a.z) ? 0u : 2u) : ((a.y >= a.z) ? 1u : 2u);
    uint kx = (kz + 1u) % 3u;
    uint ky = (kx + 1u) % 3u;
    float4 d4 = (float4)(dir, 0.0f);
    float dz = (kz == 0u) ? dir.x : ((kz == 1u) ? dir.y : dir.z);
    // Keep the winding of the sheared triangle independent of the direction's sign.
    if (dz < 0.0f) {
        uint t = kx;
        kx = ky;
        ky = t;
    }
    r.perm = (uint4)(kx, ky, kz, 3u);
    float4 d = shuffle(d4, r.perm);
    r.shear = (float3)(d.x / d.z, d.y / d.z, 1.0f / d.z);
    return r;
}

// True when the triangle (v0, v1, v2) is hit at a ray parameter strictly inside (tmin, tmax).
// Points on an edge count as hits (inclusive barycentric test); degenerate triangles never hit.
inline bool hit_triangle(const ShadowRay* r, float4 v0, float4 v1, float4 v2, float tmin, float tmax) {
    float4 o = (float4)(r->org, 0.0f);
    float4 A = shuffle(v0 - o, r->perm);
    float4 B = shuffle(v1 - o, r->perm);
    float4 C = shuffle(v2 - o, r->perm);
    float Ax = A.x - r->shear.x * A.z, Ay = A.y - r->shear.y * A.z;
    float Bx = B.x - r->shear.x * B.z, By = B.y - r->shear.y * B.z;
    float Cx = C.x - r->shear.x * C.z, Cy = C.y - r->shear.y * C.z;
    float U = Cx * By - Cy * Bx;
    float V = Ax * Cy - Ay * Cx;
    float W = Bx * Ay - By * Ax;
    if ((U < 0.0f || V < 0.0f || W < 0.0f) && (U > 0.0f || V > 0.0f || W > 0.0f)) return false;
    float det = U + V + W;
    if (det == 0.0f) return false;
    float T = U * (r->shear.z * A.z) + V * (r->shear.z * B.z) + W * (r->shear.z * C.z);
    // Compare T/det against the interval without dividing: flip signs so that det > 0.
    if (det < 0.0f) {
        det = -det;
        T = -T;
    }
    return T > tmin * det && T < tmax * det;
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
