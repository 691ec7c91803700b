// A binned-SAH BVH over the scene's triangles, flattened into the two buffers the kernels read.
// Built here rather than with Embree's rtcBuildBVH so that the OpenCL plugin has no Embree
// dependency (it can be built on machines with only an OpenCL SDK), the node layout is exactly
// the one the kernels want without a conversion pass, and the tree is bit-identical on every run
// (single-threaded, no timing-dependent task splitting).
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

namespace ilp::opencl {

// 32 bytes, read by the kernels as two float4. Nodes are in depth-first order: an interior
// node's left child is the next node, so only the right child needs an index.
struct BvhNode {
    float lo[3];
    uint32_t a;  // interior: index of the right child; leaf: first triangle (in leaf order)
    float hi[3];
    uint32_t b;  // interior: 0; leaf: number of triangles (> 0)
};
static_assert(sizeof(BvhNode) == 32, "BvhNode must match the kernels' two-float4 layout");

struct FlatBvh {
    std::vector<BvhNode> nodes;
    // Three float4 per triangle (v0, v1, v2; w = 0), in leaf order, so a leaf's triangles are
    // contiguous and no index indirection is needed on the device.
    std::vector<float> triangles;
    size_t triangle_count = 0;
    unsigned depth = 0;  // longest root-to-leaf path (nodes), bounds the kernels' stack
};

// The kernels' traversal stack holds this many entries; the builder never exceeds it.
constexpr unsigned kMaxBvhDepth = 60;

FlatBvh build_bvh(const float* positions, size_t vertex_count, const uint32_t* indices,
                  size_t triangle_count);

}  // namespace ilp::opencl
