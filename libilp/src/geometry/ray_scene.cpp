#include "geometry/ray_scene.hpp"

#include <embree3/rtcore.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "ilp/error.hpp"
#include "ilp/scene.hpp"

namespace ilp {
namespace geometry {

namespace {

// Ericson, "Real-Time Collision Detection", §5.1.5: closest point on triangle abc to p by
// Voronoi-region classification (no square roots, robust for slivers).
Vec3 closest_on_triangle(Vec3 p, Vec3 a, Vec3 b, Vec3 c) {
    Vec3 ab = b - a, ac = c - a, ap = p - a;
    float d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return a;
    Vec3 bp = p - b;
    float d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return b;
    float vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) {
        float v = d1 / (d1 - d3);
        return a + ab * v;
    }
    Vec3 cp = p - c;
    float d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return c;
    float vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) {
        float w = d2 / (d2 - d6);
        return a + ac * w;
    }
    float va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
        float w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return b + (c - b) * w;
    }
    float denom = 1.0f / (va + vb + vc);
    float v = vb * denom, w = vc * denom;
    return a + ab * v + ac * w;
}

struct PointQueryState {
    const Vec3* positions = nullptr;
    const uint32_t* indices = nullptr;  // 3 per Embree primitive
    bool stop_at_first = false;         // within(): any triangle inside the radius answers the question
    bool found = false;
    float best = 0;
    uint32_t prim = 0;
    Vec3 point;
};

bool point_query_callback(RTCPointQueryFunctionArguments* args) {
    auto* st = static_cast<PointQueryState*>(args->userPtr);
    const uint32_t* idx = st->indices + 3 * size_t(args->primID);
    Vec3 q{args->query->x, args->query->y, args->query->z};
    Vec3 c = closest_on_triangle(q, st->positions[idx[0]], st->positions[idx[1]], st->positions[idx[2]]);
    float d = length(c - q);
    if (d > args->query->radius) return false;
    st->found = true;
    st->best = d;
    st->prim = args->primID;
    st->point = c;
    // Shrinking the radius prunes the rest of the BVH; zero ends a yes/no query immediately.
    args->query->radius = st->stop_at_first ? 0.0f : d;
    return true;
}

}  // namespace

struct RayScene::Impl {
    RTCDevice device = nullptr;
    RTCScene scene = nullptr;
    std::vector<Vec3> positions;
    std::vector<uint32_t> indices;     // compact copy for point queries
    std::vector<uint32_t> to_scene;    // Embree primID -> Scene triangle index (empty: identity)
    std::string error;

    ~Impl() {
        if (scene) rtcReleaseScene(scene);
        if (device) rtcReleaseDevice(device);
    }
    uint32_t triangle_of(unsigned prim) const { return to_scene.empty() ? prim : to_scene[prim]; }
};

RayScene::RayScene(const Scene& scene) : impl_(std::make_unique<Impl>()) { build(scene, nullptr); }

RayScene::RayScene(const Scene& scene, const std::vector<uint32_t>& subset)
    : impl_(std::make_unique<Impl>()) {
    build(scene, &subset);
}

RayScene::~RayScene() = default;

void RayScene::build(const Scene& scene, const std::vector<uint32_t>* subset) {
    Impl& m = *impl_;
    m.device = rtcNewDevice(nullptr);
    if (!m.device)
        throw Error("Embree: cannot create a device (error " + std::to_string(rtcGetDeviceError(nullptr)) + ")");
    rtcSetDeviceErrorFunction(
        m.device,
        [](void* user, RTCError, const char* message) {
            static_cast<Impl*>(user)->error = message ? message : "unknown Embree error";
        },
        &m);

    m.positions = scene.positions();
    const auto& tris = scene.triangles();
    size_t count = subset ? subset->size() : tris.size();
    m.indices.resize(3 * count);
    if (subset) m.to_scene = *subset;
    for (size_t i = 0; i < count; ++i) {
        uint32_t t = subset ? (*subset)[i] : uint32_t(i);
        if (t >= tris.size()) throw Error("RayScene: triangle index out of range");
        for (int k = 0; k < 3; ++k) m.indices[3 * i + k] = tris[t].v[k];
    }

    m.scene = rtcNewScene(m.device);
    // Robust traversal: watertight edges, so rays do not leak through shared edges of closed
    // rooms (which would make "sees a sensor" and the side test lie).
    rtcSetSceneFlags(m.scene, RTC_SCENE_FLAG_ROBUST);
    if (count > 0) {
        RTCGeometry geom = rtcNewGeometry(m.device, RTC_GEOMETRY_TYPE_TRIANGLE);
        // Embree may read 16 bytes past the last float3, hence the padded vertex buffer it owns.
        auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                              RTC_FORMAT_FLOAT3, 3 * sizeof(float),
                                                              m.positions.size()));
        auto* ix = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0,
                                                                  RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                                                  count));
        if (!v || !ix) {
            rtcReleaseGeometry(geom);
            throw Error("Embree: cannot allocate geometry buffers: " + m.error);
        }
        for (size_t i = 0; i < m.positions.size(); ++i) {
            v[3 * i] = m.positions[i].x;
            v[3 * i + 1] = m.positions[i].y;
            v[3 * i + 2] = m.positions[i].z;
        }
        std::copy(m.indices.begin(), m.indices.end(), ix);
        rtcCommitGeometry(geom);
        rtcAttachGeometry(m.scene, geom);
        rtcReleaseGeometry(geom);
    }
    rtcCommitScene(m.scene);
    if (!m.error.empty()) throw Error("Embree: " + m.error);

    const Bounds& b = scene.bounds();
    float diag = b.empty() ? 1.0f : length(b.extent());
    epsilon_ = std::max(1e-6f, 1e-5f * diag);
}

bool RayScene::culls_back_faces() const {
    return rtcGetDeviceProperty(impl_->device, RTC_DEVICE_PROPERTY_BACKFACE_CULLING_ENABLED) != 0;
}

bool RayScene::occluded_ray(Vec3 o, Vec3 d, float t_near, float t_far) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRay ray;
    ray.org_x = o.x; ray.org_y = o.y; ray.org_z = o.z;
    ray.dir_x = d.x; ray.dir_y = d.y; ray.dir_z = d.z;
    ray.tnear = t_near;
    ray.tfar = t_far;
    ray.time = 0;
    ray.mask = 0xFFFFFFFFu;
    ray.id = 0;
    ray.flags = 0;
    rtcOccluded1(impl_->scene, &ctx, &ray);
    return ray.tfar < 0;  // Embree marks an occluded ray with tfar = -inf
}

bool RayScene::occluded(Vec3 a, Vec3 b, float epsilon) const {
    Vec3 d = b - a;
    float len = length(d);
    if (!(len > 2 * epsilon)) return false;
    return occluded_ray(a, d / len, epsilon, len - epsilon);
}

uint32_t RayScene::occluded_from(Vec3 o, const Vec3* targets, int count, float epsilon) const {
    count = std::min(count, kPacket);
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    RTCRay8 ray;
    alignas(32) int valid[8];
    uint32_t blocked = 0;
    for (int i = 0; i < 8; ++i) {
        ray.org_x[i] = o.x; ray.org_y[i] = o.y; ray.org_z[i] = o.z;
        ray.time[i] = 0;
        ray.mask[i] = 0xFFFFFFFFu;
        ray.id[i] = unsigned(i);
        ray.flags[i] = 0;
        valid[i] = 0;
        ray.dir_x[i] = ray.dir_y[i] = 0;
        ray.dir_z[i] = 1;
        ray.tnear[i] = 0;
        ray.tfar[i] = 0;
        if (i >= count) continue;
        Vec3 d = targets[i] - o;
        float len = length(d);
        if (!(len > 2 * epsilon)) continue;  // coincident points: nothing between them
        d = d / len;
        ray.dir_x[i] = d.x; ray.dir_y[i] = d.y; ray.dir_z[i] = d.z;
        ray.tnear[i] = epsilon;
        ray.tfar[i] = len - epsilon;
        valid[i] = -1;
    }
    rtcOccluded8(valid, impl_->scene, &ctx, &ray);
    for (int i = 0; i < count; ++i)
        if (valid[i] && ray.tfar[i] < 0) blocked |= 1u << i;
    return blocked;
}

std::optional<RayHit> RayScene::intersect(Vec3 o, Vec3 d, float t_near, float t_far) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    rh.ray.org_x = o.x; rh.ray.org_y = o.y; rh.ray.org_z = o.z;
    rh.ray.dir_x = d.x; rh.ray.dir_y = d.y; rh.ray.dir_z = d.z;
    rh.ray.tnear = t_near;
    rh.ray.tfar = t_far;
    rh.ray.time = 0;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(impl_->scene, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
    return RayHit{rh.ray.tfar, impl_->triangle_of(rh.hit.primID), rh.hit.u, rh.hit.v};
}

namespace {

// One point query for both closest() and within(): they differ only in whether the first
// triangle inside the radius ends the search.
PointQueryState run_point_query(RTCScene scene, const Vec3* positions, const uint32_t* indices, Vec3 p,
                                float radius, bool stop_at_first) {
    RTCPointQuery q;
    q.x = p.x; q.y = p.y; q.z = p.z;
    q.time = 0;
    q.radius = radius;
    RTCPointQueryContext ctx;
    rtcInitPointQueryContext(&ctx);
    PointQueryState st;
    st.positions = positions;
    st.indices = indices;
    st.stop_at_first = stop_at_first;
    rtcPointQuery(scene, &q, &ctx, point_query_callback, &st);
    return st;
}

}  // namespace

std::optional<ClosestPoint> RayScene::closest(Vec3 p, float max_distance) const {
    if (impl_->indices.empty()) return std::nullopt;
    const PointQueryState st = run_point_query(impl_->scene, impl_->positions.data(), impl_->indices.data(), p,
                                               max_distance, false);
    if (!st.found) return std::nullopt;
    return ClosestPoint{st.best, impl_->triangle_of(st.prim), st.point};
}

bool RayScene::within(Vec3 p, float radius) const {
    if (impl_->indices.empty() || !(radius >= 0)) return false;
    return run_point_query(impl_->scene, impl_->positions.data(), impl_->indices.data(), p, radius, true).found;
}

}  // namespace geometry
}  // namespace ilp
