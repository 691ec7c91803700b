// Internal ray and distance queries over an ilp::Scene, backed by Embree 3. Built once, then
// queried concurrently from any number of threads (every query is const and allocation-free).
// Kept independent of goals and candidates so that renderers and estimators can reuse it.
#pragma once
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "ilp/math.hpp"

namespace ilp {

class Scene;

namespace geometry {

struct RayHit {
    float distance;     // along the (not necessarily unit) direction, in units of |direction|
    uint32_t triangle;  // index into Scene::triangles()
    float u, v;         // barycentrics of vertices 1 and 2
};

struct ClosestPoint {
    float distance;     // Euclidean distance from the query point
    uint32_t triangle;  // index into Scene::triangles()
    Vec3 point;         // the closest surface point
};

class RayScene {
public:
    // All triangles of `scene`, or only `subset` (indices into Scene::triangles()); hits always
    // report indices into the full scene.
    explicit RayScene(const Scene& scene);
    RayScene(const Scene& scene, const std::vector<uint32_t>& subset);
    ~RayScene();
    RayScene(const RayScene&) = delete;
    RayScene& operator=(const RayScene&) = delete;

    // Whether anything lies on the open segment between a and b, ignoring `epsilon` (scene
    // units) at both ends so that points lying on surfaces do not shadow themselves.
    bool occluded(Vec3 a, Vec3 b, float epsilon) const;
    // Segments from one point to up to 8 targets, traced as one packet: rays sharing an origin
    // are coherent, and packet traversal is several times faster than 8 single rays. Bit i of
    // the result is set when the segment to targets[i] is blocked (epsilon as in occluded()).
    static constexpr int kPacket = 8;
    uint32_t occluded_from(Vec3 origin, const Vec3* targets, int count, float epsilon) const;
    // Whether anything lies along origin + t·direction for t in (t_near, t_far).
    bool occluded_ray(Vec3 origin, Vec3 direction, float t_near, float t_far) const;
    // First hit along origin + t·direction for t in (t_near, t_far).
    std::optional<RayHit> intersect(Vec3 origin, Vec3 direction, float t_near = 0.0f,
                                    float t_far = std::numeric_limits<float>::infinity()) const;

    // Closest surface point within `max_distance`, or nothing when every surface is farther.
    std::optional<ClosestPoint> closest(Vec3 p, float max_distance =
                                                    std::numeric_limits<float>::infinity()) const;
    // Whether any surface lies within `radius` of p; stops at the first one found, so it is much
    // cheaper than closest() for a yes/no answer.
    bool within(Vec3 p, float radius) const;

    // A length below which two points count as the same, relative to the scene's size: used to
    // step off surfaces before casting rays.
    float epsilon() const { return epsilon_; }
    // Whether this Embree build ignores back-facing triangles (EMBREE_BACKFACE_CULLING): code
    // that reasons about occlusion outside Embree must then defer to it.
    bool culls_back_faces() const;

private:
    void build(const Scene& scene, const std::vector<uint32_t>* subset);
    struct Impl;
    std::unique_ptr<Impl> impl_;
    float epsilon_ = 1e-5f;
};

}  // namespace geometry
}  // namespace ilp
