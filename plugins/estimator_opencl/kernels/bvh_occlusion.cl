// Any-hit traversal of the flattened wide BVH (see BvhWideNode in bvh_builder.hpp): eight vectors
// of ILP_NODE_W lanes per node (lo_x, hi_x, lo_y, hi_y, lo_z, hi_z across the children, then the
// child indices and leaf counts), triangles in packets of ILP_PACKET_W (nine vectors each) in
// leaf order.

// ILP_STACK_SIZE: kTraversalStackSize in bvh_builder.hpp, defined by the host (kernel_defines());
// the host checks each tree against it.
#define ILP_EMPTY_CHILD 0xFFFFFFFFu

#if ILP_NODE_W == 8
typedef float8 nfloat;
typedef uint8 nuint;
typedef int8 nint;
#elif ILP_NODE_W == 4
typedef float4 nfloat;
typedef uint4 nuint;
typedef int4 nint;
#else
#error "ILP_NODE_W must be 4 or 8"
#endif

// Minimum and maximum without fmin/fmax's NaN rule, which costs a compare and a blend per call
// on x86 (PoCL's CPU device: the slab test ran at a third of the speed). No operand here can be
// NaN: the bounds are finite and safe_inverse_operand8 leaves no zero component to make 0 * inf, so the
// results are the same values fmin/fmax give.
#define ILP_MIN(a, b) select((b), (a), (a) < (b))
#define ILP_MAX(a, b) select((b), (a), (a) > (b))
// Every slab test (the children's here, the cached leaf's, a packet's lanes in bvh_packet.cl)
// widens the far distance by two ulp-scale factors (Ize 2013), so that rounding never culls a
// box the ray grazes.
#define ILP_FAR_WIDEN 1.00000024f

// An occluder a work-item found: the triangle packet that blocked a ray and the box of its leaf,
// tried first on a later ray of the same work-item (the neighbouring sensor's ray toward the same
// light, the same sensor's toward the next light: such rays often end on the same triangles;
// with the first alone, 40-86 % of the occluded rays of bench_opencl's scenes ended there). It
// changes no result: a leaf box that passes the slab test below is one the full traversal
// reaches too (every ancestor's box contains it, exactly, and the slab test is monotonic in the
// box), so a hit in the cached packet is a hit the traversal would find; a miss falls through to
// the traversal.
#define ILP_NO_PACKET 0xFFFFFFFFu
typedef struct {
    float lo_x, hi_x, lo_y, hi_y, lo_z, hi_z;
    uint packet;  // ILP_NO_PACKET while empty
} ShadowCache;

// Keeps packet p, of the leaf with that box, as the cache's occluder.
__attribute__((always_inline)) inline void remember(ShadowCache* c, float lo_x, float hi_x, float lo_y, float hi_y,
                                                    float lo_z, float hi_z, uint p) {
    c->lo_x = lo_x;
    c->hi_x = hi_x;
    c->lo_y = lo_y;
    c->hi_y = hi_y;
    c->lo_z = lo_z;
    c->hi_z = hi_z;
    c->packet = p;
}

// Tests the triangle packets of a leaf; the first packet with a hit, or ILP_NO_PACKET (no
// closest hit needed).
__attribute__((always_inline)) inline uint hit_leaf(const ShadowRay* ray, __global const pfloat* packets, uint first, uint count,
                     float tmin, float tmax) {
    for (uint i = 0u; i < count; ++i)
        if (hit_packet(ray, packets + 9u * (first + i), tmin, tmax)) return first + i;
    return ILP_NO_PACKET;
}

// True when the cached packet blocks the ray (see ShadowCache).
__attribute__((always_inline)) inline bool hit_cached(const ShadowCache* c, const ShadowRay* ray, __global const pfloat* tris, float3 org,
                       float3 idir, float tmin, float tmax) {
    if (c->packet == ILP_NO_PACKET) return false;
    // The same operations as one lane of the children's test in occluded, so the same decision.
    float tx0 = (c->lo_x - org.x) * idir.x, tx1 = (c->hi_x - org.x) * idir.x;
    float ty0 = (c->lo_y - org.y) * idir.y, ty1 = (c->hi_y - org.y) * idir.y;
    float tz0 = (c->lo_z - org.z) * idir.z, tz1 = (c->hi_z - org.z) * idir.z;
    float enter = ILP_MAX(ILP_MAX(ILP_MIN(tx0, tx1), ILP_MIN(ty0, ty1)), ILP_MAX(ILP_MIN(tz0, tz1), tmin));
    float leave = ILP_MIN(ILP_MIN(ILP_MAX(tx0, tx1), ILP_MAX(ty0, ty1)), ILP_MIN(ILP_MAX(tz0, tz1), tmax)) *
                  ILP_FAR_WIDEN;
    return enter <= leave && hit_packet(ray, tris + 9u * c->packet, tmin, tmax);
}

// True when anything blocks the segment org + t * dir, t in (tmin, tmax), for the ray set up by
// make_shadow_rays8 (its constants and inverse direction idir). The two caches are tried first;
// both hold the occluder found on return true.
__attribute__((always_inline)) inline bool occluded(__global const nfloat* nodes, uint node_count, __global const pfloat* tris,
                     const ShadowRay* rayp, float3 org, float3 idir, float tmin, float tmax, ShadowCache* cache,
                     ShadowCache* other) {
    if (node_count == 0u) return false;
    const ShadowRay ray = *rayp;
    if (hit_cached(cache, &ray, tris, org, idir, tmin, tmax)) {
        *other = *cache;
        return true;
    }
    if (hit_cached(other, &ray, tris, org, idir, tmin, tmax)) {
        *cache = *other;
        return true;
    }
    const nfloat ox = (nfloat)(org.x), oy = (nfloat)(org.y), oz = (nfloat)(org.z);
    const nfloat ix = (nfloat)(idir.x), iy = (nfloat)(idir.y), iz = (nfloat)(idir.z);
    uint stack[ILP_STACK_SIZE];
    int top = 0;
    uint node = 0u;
    for (;;) {
        __global const nfloat* n = nodes + 8u * node;
        // All the child boxes in one slab test.
        nfloat tx0 = (n[0] - ox) * ix, tx1 = (n[1] - ox) * ix;
        nfloat ty0 = (n[2] - oy) * iy, ty1 = (n[3] - oy) * iy;
        nfloat tz0 = (n[4] - oz) * iz, tz1 = (n[5] - oz) * iz;
        nfloat enter = ILP_MAX(ILP_MAX(ILP_MIN(tx0, tx1), ILP_MIN(ty0, ty1)), ILP_MAX(ILP_MIN(tz0, tz1), (nfloat)(tmin)));
        nfloat leave = ILP_MIN(ILP_MIN(ILP_MAX(tx0, tx1), ILP_MAX(ty0, ty1)), ILP_MIN(ILP_MAX(tz0, tz1), (nfloat)(tmax))) *
                       ILP_FAR_WIDEN;
        __global const nuint* links = (__global const nuint*)n;  // the child indices and leaf counts
        nuint child = links[6];
        nuint count = links[7];
        nint hit = (enter <= leave) & (child != (nuint)(ILP_EMPTY_CHILD));
        // Leaves are tested as soon as they are reached (an early exit skips the rest);
        // interior children go on the stack.
#define ILP_VISIT(c)                                                                        \
        if (hit.c) {                                                                       \
            if (count.c != 0u) {                                                           \
                uint p = hit_leaf(&ray, tris, child.c, count.c, tmin, tmax);               \
                if (p != ILP_NO_PACKET) {                                                  \
                    remember(cache, n[0].c, n[1].c, n[2].c, n[3].c, n[4].c, n[5].c, p);    \
                    *other = *cache;                                                       \
                    return true;                                                           \
                }                                                                          \
            } else {                                                                       \
                stack[top++] = child.c;                                                    \
            }                                                                              \
        }
        if (any(hit)) {  // most nodes a ray reaches miss all their children: one test skips them
            ILP_VISIT(s0)
            ILP_VISIT(s1)
            ILP_VISIT(s2)
            ILP_VISIT(s3)
#if ILP_NODE_W == 8
            ILP_VISIT(s4)
            ILP_VISIT(s5)
            ILP_VISIT(s6)
            ILP_VISIT(s7)
#endif
        }
#undef ILP_VISIT
        if (top == 0) return false;
        node = stack[--top];
    }
}
