// A binned-SAH BVH over the scene's triangles, flattened into the two buffers the kernels read.
// Built here rather than with Embree's rtcBuildBVH so that the OpenCL plugin has no Embree
// dependency (it can be built on machines with only an OpenCL SDK), the node layout is exactly
// the one the kernels want without a conversion pass, and the tree is bit-identical on every run
// (single-threaded, no timing-dependent task splitting).
#pragma once
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace ilp::opencl {

// The binary tree the SAH builder produces: 32 bytes, depth-first (left child = next node).
struct BvhNode {
    float lo[3];
    uint32_t a;  // interior: index of the right child; leaf: first triangle (in leaf order)
    float hi[3];
    uint32_t b;  // interior: 0; leaf: number of triangles (> 0)
};

// What the kernels traverse: the binary tree collapsed to kNodeWidth children per node, read as
// eight vectors of kNodeWidth lanes. The bounds are stored per axis across the children
// (structure of arrays), so one vector slab test checks all children at once: SIMD lanes on a
// CPU device, and a fraction of the node fetches and stack operations of a binary tree on a GPU.
// The kernels are compiled with the same widths (ILP_NODE_W, ILP_PACKET_W: kernel_defines()).
// 8-wide nodes over packets of four triangles: bench_opencl on PoCL (AVX-512), opencl Mrays per
// CPU second, medians of four alternating runs against 4/4: breakfast-room 5.13 -> 5.72,
// sibenik 5.57 -> 6.25, the others within noise; 8/8 wastes lanes on small leaves (veach-ajar
// 17.8 -> 16.0).
constexpr uint32_t kEmptyChild = 0xFFFFFFFFu;
constexpr unsigned kNodeWidth = 8;
constexpr unsigned kPacketWidth = 4;
struct BvhWideNode {
    float lo_x[kNodeWidth], hi_x[kNodeWidth], lo_y[kNodeWidth], hi_y[kNodeWidth], lo_z[kNodeWidth],
        hi_z[kNodeWidth];
    uint32_t child[kNodeWidth];  // interior: node index; leaf: first packet; kEmptyChild: unused slot
    uint32_t count[kNodeWidth];  // 0: interior; > 0: leaf with that many triangle packets
};
static_assert(sizeof(BvhWideNode) == 32 * kNodeWidth, "BvhWideNode must match the kernels' layout");
static_assert(kNodeWidth == 4 || kNodeWidth == 8, "OpenCL C vectors of 4 or 8 lanes");
static_assert(kPacketWidth == 4 || kPacketWidth == 8, "OpenCL C vectors of 4 or 8 lanes");

struct FlatBvh {
    std::vector<BvhWideNode> nodes;
    // Triangles in packets of kPacketWidth, structure of arrays: nine vectors per packet (v0.x,
    // v0.y, v0.z, v1.x, ..., v2.z across the packet's triangles), so one vector watertight test
    // checks kPacketWidth triangles. A leaf's packets are contiguous; unused lanes hold a degenerate all-zero
    // triangle, which never hits. No index indirection is needed on the device.
    std::vector<float> packets;
    size_t packet_count = 0;
    size_t triangle_count = 0;
    unsigned binary_depth = 0;  // longest root-to-leaf path of the binary tree
    unsigned stack_need = 0;    // most entries the kernels' traversal stack can hold at once
};

// Entries in the kernels' traversal stack (ILP_STACK_SIZE, from kernel_defines()): the builder
// limits the tree's depth so that stack_need never exceeds it.
constexpr unsigned kTraversalStackSize = 96;

// The kernels' layout macros (widths, stack size), to put before their source.
std::string kernel_defines();

FlatBvh build_bvh(const float* positions, size_t vertex_count, const uint32_t* indices,
                  size_t triangle_count);

}  // namespace ilp::opencl
