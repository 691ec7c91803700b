#include "bvh_builder.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ilp::opencl {
namespace {

struct Box {
    float lo[3] = {std::numeric_limits<float>::infinity(), std::numeric_limits<float>::infinity(),
                   std::numeric_limits<float>::infinity()};
    float hi[3] = {-std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                   -std::numeric_limits<float>::infinity()};
    void extend(const float* p) {
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], p[k]);
            hi[k] = std::max(hi[k], p[k]);
        }
    }
    void extend(const Box& b) {
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], b.lo[k]);
            hi[k] = std::max(hi[k], b.hi[k]);
        }
    }
    bool empty() const { return !(lo[0] <= hi[0]); }
    float half_area() const {
        if (empty()) return 0.0f;
        float dx = hi[0] - lo[0], dy = hi[1] - lo[1], dz = hi[2] - lo[2];
        return dx * dy + dy * dz + dz * dx;
    }
};

constexpr int kBins = 16;
constexpr size_t kPacket = kPacketWidth;
constexpr size_t kLeafTarget = kPacket;   // SAH may stop earlier; never split below this
constexpr size_t kLeafMax = 4 * kPacket;  // above this, split even when SAH prefers a leaf
constexpr size_t kPacketFloats = 9 * kPacket;
// SAH costs relative to one triangle test: a box test is cheaper than a triangle test. 0.5
// (deeper trees, smaller leaves) against 1.0: veach-ajar +9 %, sibenik +2 %, breakfast-room
// -2 %, the rest within noise (bench_opencl, paired; see bench/RESULTS.md).
constexpr float kTraversalCost = 0.5f;  // one node's box test vs one packet test

float packets_of(size_t n) { return float((n + kPacket - 1) / kPacket); }

class Builder {
public:
    Builder(const float* positions, const uint32_t* indices, size_t n)
        : positions_(positions), indices_(indices), boxes_(n), centroids_(3 * n), order_(n) {
        for (size_t t = 0; t < n; ++t) {
            for (int c = 0; c < 3; ++c) boxes_[t].extend(positions_ + 3 * size_t(indices_[3 * t + c]));
            for (int k = 0; k < 3; ++k)
                centroids_[3 * t + k] = 0.5f * (boxes_[t].lo[k] + boxes_[t].hi[k]);
            order_[t] = uint32_t(t);
        }
    }

    FlatBvh run(unsigned max_depth) {
        FlatBvh out;
        if (order_.empty()) return out;
        max_depth_ = max_depth;
        binary_.clear();
        binary_.reserve(2 * order_.size() / kLeafTarget + 1);
        build(0, order_.size(), 1, out.binary_depth);
        collapse(out);
        out.triangle_count = order_.size();
        out.packet_count = out.packets.size() / kPacketFloats;
        return out;
    }

private:
    // Emits the subtree of order_[begin, end) in depth-first order; returns its node index.
    size_t build(size_t begin, size_t end, unsigned depth, unsigned& max_seen) {
        max_seen = std::max(max_seen, depth);
        size_t index = binary_.size();
        binary_.push_back({});
        Box bounds, cbounds;
        for (size_t i = begin; i < end; ++i) {
            bounds.extend(boxes_[order_[i]]);
            cbounds.extend(&centroids_[3 * size_t(order_[i])]);
        }
        size_t count = end - begin;
        size_t mid = count > kLeafTarget && depth < max_depth_ ? split(begin, end, bounds, cbounds) : begin;
        if (mid == begin || mid == end) {
            BvhNode& node = binary_[index];
            set_bounds(node, bounds);
            node.a = uint32_t(begin);
            node.b = uint32_t(count);
            return index;
        }
        build(begin, mid, depth + 1, max_seen);
        size_t right = build(mid, end, depth + 1, max_seen);
        BvhNode& node = binary_[index];  // the vector may have grown: index, not reference
        set_bounds(node, bounds);
        node.a = uint32_t(right);
        node.b = 0;
        return index;
    }

    static float half_area(const BvhNode& n) {
        float dx = n.hi[0] - n.lo[0], dy = n.hi[1] - n.lo[1], dz = n.hi[2] - n.lo[2];
        return dx * dy + dy * dz + dz * dx;
    }

    // Collapses the binary tree into kNodeWidth-wide nodes, in depth-first order from the root.
    void collapse(FlatBvh& out) {
        out.nodes.clear();
        out.packets.clear();
        out.nodes.reserve(binary_.size() / 2 + 1);
        if (binary_[0].b > 0) {  // the whole scene is one leaf: a root with a single slot
            out.nodes.push_back(empty_node());
            uint32_t first = 0, count = 0;
            emit_packets(out, binary_[0], first, count);
            put_child(out.nodes[0], 0, binary_[0], first, count);
            out.stack_need = 0;
            return;
        }
        out.stack_need = emit(out, 0);
    }

    // Appends the leaf's triangles as packets (SoA); returns the first packet and count.
    void emit_packets(FlatBvh& out, const BvhNode& leaf, uint32_t& first, uint32_t& count) {
        first = uint32_t(out.packets.size() / kPacketFloats);
        count = uint32_t(packets_of(leaf.b));
        size_t base = out.packets.size();
        out.packets.resize(base + kPacketFloats * size_t(count), 0.0f);
        for (uint32_t i = 0; i < leaf.b; ++i) {
            const uint32_t* tri = indices_ + 3 * size_t(order_[leaf.a + i]);
            float* packet = &out.packets[base + kPacketFloats * (i / kPacket)];
            for (int v = 0; v < 3; ++v) {
                const float* p = positions_ + 3 * size_t(tri[v]);
                for (int k = 0; k < 3; ++k) packet[(3 * v + k) * kPacket + i % kPacket] = p[k];
            }
        }
    }

    static BvhWideNode empty_node() {
        BvhWideNode n{};
        for (unsigned i = 0; i < kNodeWidth; ++i) {
            n.child[i] = kEmptyChild;
            n.count[i] = 0;
        }
        return n;
    }

    static void put_child(BvhWideNode& n, int slot, const BvhNode& b, uint32_t child, uint32_t count) {
        n.lo_x[slot] = b.lo[0];
        n.lo_y[slot] = b.lo[1];
        n.lo_z[slot] = b.lo[2];
        n.hi_x[slot] = b.hi[0];
        n.hi_y[slot] = b.hi[1];
        n.hi_z[slot] = b.hi[2];
        n.child[slot] = child;
        n.count[slot] = count;
    }

    // Emits the wide node for binary interior node `b`; returns the stack entries its subtree
    // can need: the traversal pushes every hit interior child, then pops one.
    unsigned emit(FlatBvh& out, size_t b) {
        size_t kids[kNodeWidth] = {b + 1, binary_[b].a};
        int k = 2;
        while (k < int(kNodeWidth)) {  // open the interior child with the largest surface: best SAH collapse
            int pick = -1;
            for (int i = 0; i < k; ++i)
                if (binary_[kids[i]].b == 0 && (pick < 0 || half_area(binary_[kids[i]]) > half_area(binary_[kids[pick]])))
                    pick = i;
            if (pick < 0) break;
            size_t open = kids[pick];
            kids[pick] = open + 1;
            kids[k++] = binary_[open].a;
        }
        size_t index = out.nodes.size();
        out.nodes.push_back(empty_node());
        unsigned interior = 0, deepest = 0;
        for (int i = 0; i < k; ++i) {
            const BvhNode& c = binary_[kids[i]];
            if (c.b > 0) {
                uint32_t first = 0, count = 0;
                emit_packets(out, c, first, count);
                put_child(out.nodes[index], i, c, first, count);
            } else {
                ++interior;
                uint32_t child_index = uint32_t(out.nodes.size());  // emit() appends it next
                deepest = std::max(deepest, emit(out, kids[i]));
                put_child(out.nodes[index], i, binary_[kids[i]], child_index, 0);
            }
        }
        return interior == 0 ? 0 : std::max(interior, interior - 1 + deepest);
    }

    static void set_bounds(BvhNode& node, const Box& b) {
        for (int k = 0; k < 3; ++k) {
            node.lo[k] = b.lo[k];
            node.hi[k] = b.hi[k];
        }
    }

    // Best binned-SAH partition over all three axes; returns the split point, or `begin` when a
    // leaf is cheaper (and small enough) or the centroids cannot be separated.
    size_t split(size_t begin, size_t end, const Box& bounds, const Box& cbounds) {
        size_t count = end - begin;
        float best_cost = std::numeric_limits<float>::infinity();
        int best_axis = -1, best_bin = 0;
        for (int axis = 0; axis < 3; ++axis) {
            float extent = cbounds.hi[axis] - cbounds.lo[axis];
            if (!(extent > 0.0f)) continue;
            float scale = kBins / extent;
            Box bin_box[kBins];
            size_t bin_count[kBins] = {};
            for (size_t i = begin; i < end; ++i) {
                uint32_t t = order_[i];
                int b = bin_of(centroids_[3 * size_t(t) + axis], cbounds.lo[axis], scale);
                bin_box[b].extend(boxes_[t]);
                ++bin_count[b];
            }
            // Sweep from the right to get the right-hand areas, then from the left.
            float right_area[kBins];
            size_t right_count[kBins];
            Box acc;
            size_t n = 0;
            for (int b = kBins - 1; b > 0; --b) {
                acc.extend(bin_box[b]);
                n += bin_count[b];
                right_area[b] = acc.half_area();
                right_count[b] = n;
            }
            Box left;
            size_t nl = 0;
            for (int b = 0; b < kBins - 1; ++b) {
                left.extend(bin_box[b]);
                nl += bin_count[b];
                size_t nr = right_count[b + 1];
                if (nl == 0 || nr == 0) continue;
                float cost = left.half_area() * packets_of(nl) + right_area[b + 1] * packets_of(nr);
                if (cost < best_cost) {
                    best_cost = cost;
                    best_axis = axis;
                    best_bin = b;
                }
            }
        }
        if (best_axis < 0) return begin;  // all centroids coincide: nothing to separate
        float leaf_cost = packets_of(count);
        float split_cost = kTraversalCost + best_cost / std::max(bounds.half_area(), 1e-30f);
        if (split_cost >= leaf_cost && count <= kLeafMax) return begin;
        int axis = best_axis;
        float lo = cbounds.lo[axis];
        float scale = kBins / (cbounds.hi[axis] - lo);
        auto it = std::stable_partition(order_.begin() + std::ptrdiff_t(begin),
                                        order_.begin() + std::ptrdiff_t(end), [&](uint32_t t) {
                                            return bin_of(centroids_[3 * size_t(t) + axis], lo, scale) <= best_bin;
                                        });
        return size_t(it - order_.begin());
    }

    static int bin_of(float c, float lo, float scale) {
        int b = int((c - lo) * scale);
        return std::min(std::max(b, 0), kBins - 1);
    }

    const float* positions_;
    const uint32_t* indices_;
    unsigned max_depth_ = 0;
    std::vector<BvhNode> binary_;
    std::vector<Box> boxes_;
    std::vector<float> centroids_;
    std::vector<uint32_t> order_;
};

}  // namespace

std::string kernel_defines() {
    return "#define ILP_NODE_W " + std::to_string(kNodeWidth) + "u\n#define ILP_PACKET_W " +
           std::to_string(kPacketWidth) + "u\n#define ILP_STACK_SIZE " + std::to_string(kTraversalStackSize) +
           "\n";
}

FlatBvh build_bvh(const float* positions, size_t vertex_count, const uint32_t* indices,
                  size_t triangle_count) {
    if (triangle_count > std::numeric_limits<uint32_t>::max() / 2)
        throw std::length_error("too many triangles for 32-bit BVH indices");
    for (size_t i = 0; i < 3 * triangle_count; ++i)
        if (indices[i] >= vertex_count)
            throw std::out_of_range("triangle " + std::to_string(i / 3) + " references vertex " +
                                    std::to_string(indices[i]) + " of " +
                                    std::to_string(vertex_count));
    Builder builder(positions, indices, triangle_count);
    // A depth of 48 is never reached by SAH on real scenes (~30 for 270k triangles); the loop
    // only guards degenerate inputs (e.g. thousands of nested boxes) against stack overflow.
    for (unsigned depth = 48;; depth = depth * 3 / 4) {
        FlatBvh bvh = builder.run(depth);
        if (bvh.stack_need <= kTraversalStackSize || depth < 8) return bvh;
    }
}

}  // namespace ilp::opencl
