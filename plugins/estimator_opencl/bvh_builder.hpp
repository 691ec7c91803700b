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

// The binary tree the SAH builder produces: 32 bytes, depth-first (left child = next node).
struct BvhNode {
    float lo[3];
    uint32_t a;  // interior: index of the right child; leaf: first triangle (in leaf order)
    float hi[3];
    uint32_t b;  // interior: 0; leaf: number of triangles (> 0)
};

// What the kernels traverse: the binary tree collapsed to 4 children per node, 128 bytes read as
// eight float4. The bounds are stored per axis across the four children (structure of arrays),
// so one float4 slab test checks all four children at once: SSE/AVX lanes on a CPU device, and
// a quarter of the node fetches and stack operations of a binary tree on a GPU.
constexpr uint32_t kEmptyChild = 0xFFFFFFFFu;
struct Bvh4Node {
    float lo_x[4], hi_x[4], lo_y[4], hi_y[4], lo_z[4], hi_z[4];
    uint32_t child[4];  // interior: node index; leaf: first packet; kEmptyChild: unused slot
    uint32_t count[4];  // 0: interior; > 0: leaf with that many triangle packets
};
static_assert(sizeof(Bvh4Node) == 128, "Bvh4Node must match the kernels' eight-float4 layout");

struct FlatBvh {
    std::vector<Bvh4Node> nodes;
    // Triangles in packets of four, structure of arrays: nine float4 per packet (v0.x, v0.y,
    // v0.z, v1.x, ..., v2.z across the four triangles), so one float4 watertight test checks four
    // triangles. A leaf's packets are contiguous; unused lanes hold a degenerate all-zero
    // triangle, which never hits. No index indirection is needed on the device.
    std::vector<float> packets;
    size_t packet_count = 0;
    size_t triangle_count = 0;
    unsigned binary_depth = 0;  // longest root-to-leaf path of the binary tree
    unsigned stack_need = 0;    // most entries the kernels' traversal stack can hold at once
};

// Entries in the kernels' traversal stack (ILP_STACK_SIZE in bvh_occlusion.cl): the builder
// limits the tree's depth so that stack_need never exceeds it.
constexpr unsigned kTraversalStackSize = 96;

FlatBvh build_bvh(const float* positions, size_t vertex_count, const uint32_t* indices,
                  size_t triangle_count);

}  // namespace ilp::opencl
