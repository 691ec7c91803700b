// Any-hit traversal of the flattened BVH (see bvh_builder.hpp): 32-byte nodes as two float4
// in depth-first order (left child = next node), triangles as three float4 in leaf order.

// Must be >= kMaxBvhDepth in bvh_builder.hpp; the host checks the built tree against it.
#define ILP_STACK_SIZE 64

// True when anything blocks the segment org + t * dir, t in (tmin, tmax).
inline bool occluded(__global const float4* nodes, uint node_count, __global const float4* tris,
                     float3 org, float3 dir, float tmin, float tmax) {
    if (node_count == 0u) return false;
    ShadowRay ray = make_shadow_ray(org, dir);
    float3 idir = safe_inverse(dir);
    uint stack[ILP_STACK_SIZE];
    int top = 0;
    uint node = 0u;
    for (;;) {
        float4 lo = nodes[2u * node];
        float4 hi = nodes[2u * node + 1u];
        if (hit_box(lo.xyz, hi.xyz, org, idir, tmin, tmax)) {
            uint a = as_uint(lo.w);
            uint count = as_uint(hi.w);
            if (count == 0u) {
                stack[top++] = a;  // right child later
                node += 1u;        // left child now
                continue;
            }
            for (uint i = 0u; i < count; ++i) {
                uint t = 3u * (a + i);
                if (hit_triangle(&ray, tris[t], tris[t + 1u], tris[t + 2u], tmin, tmax)) return true;
            }
        }
        if (top == 0) return false;
        node = stack[--top];
    }
}
