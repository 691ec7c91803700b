// Any-hit traversal of the same wide BVH by eight coherent rays at once (a tile's sensors toward
// one light), one ray per lane: each node's children are tested one at a time against all the
// packet's live lanes, each leaf triangle against the lanes whose slab test reached its leaf. A
// lane leaves the packet when a triangle blocks it; the traversal ends when no lane is left.
// Where occluded (bvh_occlusion.cl) spends one narrow vector operation per node or triangle
// packet on each ray, this spends one 8-lane operation per child box or triangle on eight rays:
// the rays of a tile start a few centimetres apart and end at the same point, so they reach
// nearly the same nodes.
//
// Each lane's decisions are the single-ray ones: the slab test and the watertight test are the
// same operations per lane (see hit_triangle8), a lane is declared blocked only by a triangle of a
// leaf its own slab test reached, and a box a lane's test passes has ancestors it passes too (the
// boxes nest, the test is monotonic in the box), so every lane ends blocked exactly when an
// independent traversal of its ray finds a hit.

// Lanes of `live` whose ray passes the box, with the operations of one lane of occluded's
// children test.
__attribute__((always_inline)) inline int8 box_lanes8(const ShadowPacket8* r, float lo_x, float hi_x, float lo_y, float hi_y, float lo_z,
                       float hi_z, float tmin, float8 tmax, int8 live) {
    const float8 tx0 = ((float8)(lo_x) - r->px) * r->ix, tx1 = ((float8)(hi_x) - r->px) * r->ix;
    const float8 ty0 = ((float8)(lo_y) - r->py) * r->iy, ty1 = ((float8)(hi_y) - r->py) * r->iy;
    const float8 tz0 = ((float8)(lo_z) - r->pz) * r->iz, tz1 = ((float8)(hi_z) - r->pz) * r->iz;
    const float8 enter =
        ILP_MAX(ILP_MAX(ILP_MIN(tx0, tx1), ILP_MIN(ty0, ty1)), ILP_MAX(ILP_MIN(tz0, tz1), (float8)(tmin)));
    const float8 leave = ILP_MIN(ILP_MIN(ILP_MAX(tx0, tx1), ILP_MAX(ty0, ty1)), ILP_MIN(ILP_MAX(tz0, tz1), tmax)) *
                         ILP_FAR_WIDEN;
    return live & (enter <= leave);
}

// Lanes of `reach` that a triangle of packet p blocks.
__attribute__((always_inline)) inline int8 packet_lanes8(const ShadowPacket8* r, __global const float* p, float tmin, float8 tmax, int8 reach) {
    int8 blocked = (int8)(0);
    for (uint t = 0u; t < ILP_PACKET_W; ++t) {
        const int8 h = hit_triangle8(r, p[t], p[ILP_PACKET_W + t], p[2u * ILP_PACKET_W + t], p[3u * ILP_PACKET_W + t],
                                     p[4u * ILP_PACKET_W + t], p[5u * ILP_PACKET_W + t], p[6u * ILP_PACKET_W + t],
                                     p[7u * ILP_PACKET_W + t], p[8u * ILP_PACKET_W + t], tmin, tmax) &
                       reach & ~blocked;
        blocked |= h;
        if (!any(reach & ~blocked)) break;
    }
    return blocked;
}

// The lanes of `live` whose segment (tmin, tmax) is blocked. The cache (bvh_occlusion.cl's
// ShadowCache, here the tile's: the leaf that last blocked a lane, tried first for the tile's rays
// toward the next light) is tried first and holds the leaf of the last block found.
__attribute__((always_inline)) inline int8 occluded8(__global const float* nodes, uint node_count, __global const float* tris,
                      const ShadowPacket8* r, float tmin, float8 tmax, int8 live, ShadowCache* cache) {
    int8 blocked = (int8)(0);
    if (node_count == 0u || !any(live)) return blocked;
    const uint packet_floats = 9u * ILP_PACKET_W;
    if (cache->packet != ILP_NO_PACKET) {
        const int8 reach = box_lanes8(r, cache->lo_x, cache->hi_x, cache->lo_y, cache->hi_y, cache->lo_z,
                                      cache->hi_z, tmin, tmax, live);
        if (any(reach)) {
            blocked = packet_lanes8(r, tris + packet_floats * cache->packet, tmin, tmax, reach);
            live &= ~blocked;
            if (!any(live)) return blocked;
        }
    }
    uint stack[ILP_STACK_SIZE];
    int top = 0;
    uint node = 0u;
    for (;;) {
        __global const float* n = nodes + 8u * ILP_NODE_W * node;
        __global const uint* links = (__global const uint*)n;  // the child indices and leaf counts
        for (uint c = 0u; c < ILP_NODE_W; ++c) {
            const uint child = links[6u * ILP_NODE_W + c];
            if (child == ILP_EMPTY_CHILD) continue;
            const float lo_x = n[c], hi_x = n[ILP_NODE_W + c], lo_y = n[2u * ILP_NODE_W + c],
                        hi_y = n[3u * ILP_NODE_W + c], lo_z = n[4u * ILP_NODE_W + c], hi_z = n[5u * ILP_NODE_W + c];
            const int8 reach = box_lanes8(r, lo_x, hi_x, lo_y, hi_y, lo_z, hi_z, tmin, tmax, live);
            if (!any(reach)) continue;
            const uint count = links[7u * ILP_NODE_W + c];
            if (count == 0u) {
                stack[top++] = child;
                continue;
            }
            // A leaf: its packets against the lanes that reached it.
            for (uint i = 0u; i < count; ++i) {
                const int8 b = packet_lanes8(r, tris + packet_floats * (child + i), tmin, tmax, reach & live);
                if (any(b)) {
                    blocked |= b;
                    live &= ~b;
                    remember(cache, lo_x, hi_x, lo_y, hi_y, lo_z, hi_z, child + i);
                    if (!any(live)) return blocked;
                    if (!any(reach & live)) break;
                }
            }
        }
        if (top == 0) return blocked;
        node = stack[--top];
    }
}
