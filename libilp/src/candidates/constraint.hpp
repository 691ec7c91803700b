// What admissible() needs after build(): the geometry queries and a compact record of which
// grid cells survived the free-space and visibility filters (paper §3.6 keeps refined lights
// where candidates could have been).
#pragma once
#include <cstdint>
#include <memory>
#include <unordered_map>
#include <vector>

#include "geometry/ray_scene.hpp"
#include "ilp/admissible_space.hpp"
#include "ilp/candidates.hpp"

namespace ilp {

// A bitset over a regular grid of cells; cell (i, j, k) has centre origin + (i+½, j+½, k+½)·cell.
struct CellGrid {
    Vec3 origin;
    float cell = 1;
    int64_t n[3] = {0, 0, 0};
    std::vector<uint64_t> bits;

    size_t size() const { return size_t(n[0] * n[1] * n[2]); }
    size_t index(int64_t i, int64_t j, int64_t k) const { return size_t((k * n[1] + j) * n[0] + i); }
    Vec3 centre(int64_t i, int64_t j, int64_t k) const {
        return origin + Vec3(float(i) + 0.5f, float(j) + 0.5f, float(k) + 0.5f) * cell;
    }
    void set(size_t idx) { bits[idx >> 6] |= uint64_t(1) << (idx & 63); }
    bool get(size_t idx) const { return (bits[idx >> 6] >> (idx & 63)) & 1; }
    bool get(int64_t i, int64_t j, int64_t k) const {
        if (i < 0 || j < 0 || k < 0 || i >= n[0] || j >= n[1] || k >= n[2]) return false;
        return get(index(i, j, k));
    }
    void allocate() { bits.assign((size() + 63) / 64, 0); }
};

// Sensor positions bucketed by a cubic cell of side `radius`: "is any sensor closer than radius"
// costs O(local density) (the 27 surrounding buckets).
class SensorHash {
public:
    SensorHash() = default;
    SensorHash(const SensorSet& sensors, float radius);
    bool any_within(Vec3 p) const;
    bool empty() const { return positions_.empty(); }

private:
    struct Cell { int64_t v[3]; };
    Cell cell_of(Vec3 p) const;
    static uint64_t key(const Cell& c);
    std::vector<Vec3> positions_;
    float r_ = 0;
    std::unordered_map<uint64_t, std::vector<uint32_t>> buckets_;
};

// ILP_NO_EXPORT: a nested type takes the visibility of its exported class; its members are
// internals, not API.
struct ILP_NO_EXPORT CandidateSet::Constraint {
    Bounds domain;
    AdmissibleSpace space;        // valid() when lights must stay in the admissible air
    SensorHash goal;              // min_distance_goal (empty hash: no constraint)
    float goal_distance = 0;
    float mounting_offset = 0;    // mounted sets: lights sit this far off the mount surface ...
    float mounting_tolerance = 0; // ... give or take this
    std::shared_ptr<const geometry::RayScene> rays;       // the whole scene
    std::shared_ptr<const geometry::RayScene> mounting;   // mounting surfaces only (or null)
    float free_distance = 0;      // closest surface of `clearance` must be at least this far
    std::shared_ptr<const geometry::RayScene> clearance;  // every surface, or for mounted sets
                                                          // every surface but the mount (null: none)
    float near_geometry = 0;      // > 0: some surface within this distance
    float mounting_distance = 0;  // mounting: some mounting surface within this distance ...
    std::unordered_map<uint32_t, Vec3> mounting_normals;  // ... on its measured side
    bool mounted = false;         // cells record candidate positions, not free cell centres
    bool use_cells = false;       // false: no visibility record (require_visible was off)
    CellGrid cells;               // cells that passed free space (+ near geometry) and visibility

    bool admissible(Vec3 p) const;
    // Mounted sets: p projected onto the mount surface at mounting_offset (p itself when no
    // mount surface lies within `radius`).
    Vec3 onto_mount(Vec3 p, float radius) const;
};

}  // namespace ilp
