// The "sees a sensor" filter: whether a point has a clear segment to the measured side of at
// least one sensor. Cells that see nothing (inside solids, above vaults, outside the building)
// must rule out every facing sensor, so they set the cost of building candidates; this makes
// those proofs cheap without changing a single answer (see sensor_visibility.cpp).
#pragma once
#include <cstdint>
#include <vector>

#include "geometry/ray_scene.hpp"
#include "ilp/sensor.hpp"

namespace ilp {

class Scene;

namespace candidates {

class SensorVisibility {
public:
    // A triangle prepared for the "segment surely crosses it" test (planes in double).
    struct Blocker {
        double n[3] = {0, 0, 0}, offset = 0;  // unit normal, n·x = offset on the plane
        double edge_n[3][3] = {};             // inward unit normals of the edges, in the plane
        double edge_c[3] = {0, 0, 0};         // edge_n[i]·x - edge_c[i] = distance inside edge i
        bool valid = false;
    };
    // Scratch state of one thread's run over consecutive points. It only decides which sensor
    // is tried first and which rays are settled without Embree; answers never depend on it.
    class Walk {
    public:
        explicit Walk(size_t sensors) : memo_(sensors, kNone) {}

    private:
        friend class SensorVisibility;
        static constexpr uint32_t kNone = 0xFFFFFFFFu;
        uint32_t hint_ = kNone;           // the sensor the last visible point saw
        Blocker recent_[2];               // the last blockers found, most useful first
        std::vector<uint32_t> memo_;      // per sensor: index into blockers_ of its last blocker
        std::vector<Blocker> blockers_;
    };

    // `rays` must be built over all of `scene`'s triangles; the three must outlive this.
    SensorVisibility(const Scene& scene, const geometry::RayScene& rays, const SensorSet& sensors);

    bool sees_any(Vec3 p, Walk& walk) const;
    // The filter as it was before the cache: every facing sensor by Embree, 8-ray packets in a
    // salted strided order. Kept as the reference the tests and bench/bench_candidates compare
    // sees_any() with; `salt` changes only the order.
    bool sees_any_brute_force(Vec3 p, uint64_t salt) const;

    size_t sensor_count() const { return sensors_.size(); }

private:
    void prepare(uint32_t triangle, Blocker& b) const;
    bool surely_blocks(const Blocker& b, const double p[3], Vec3 target, double length) const;

    const Scene& scene_;
    const geometry::RayScene& rays_;
    const SensorSet& sensors_;
    std::vector<uint32_t> order_;  // sensors along a Morton curve: neighbours in space adjacent
    bool cache_ = true;            // off when Embree culls back faces (the test ignores sides)
    double margin_ = 0;            // how far inside a triangle a crossing must be to count
};

}  // namespace candidates
}  // namespace ilp
