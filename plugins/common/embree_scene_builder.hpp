// The Embree side shared by the in-tree Embree plugins (estimator_direct, estimator_pathtrace):
// a device that records Embree's error messages, the two-sided triangle BVH of a scene
// descriptor, one occlusion ray and one closest-hit ray. The descriptor is the one the SDK's adapter has already
// checked (ilp/plugin_descriptors.hpp), so nothing here validates it again.
#pragma once
#include <embree3/rtcore.h>

#include <limits>
#include <mutex>
#include <string>

#include "ilp/plugin_abi.h"

namespace ilp::embree {

// An Embree device (rtcNewDevice with `config`, e.g. "threads=4", or NULL for Embree's
// defaults) whose error callback keeps the last message for the Failure that reports it.
// Throws Failure (ILP_STATUS_DEVICE_ERROR) when Embree cannot create it.
class Device {
public:
    explicit Device(const char* config);
    ~Device();
    Device(const Device&) = delete;
    Device& operator=(const Device&) = delete;

    RTCDevice handle() const { return device_; }
    // Throws the Failure for the error Embree reported since the last call, if any: out of
    // memory as ILP_STATUS_OUT_OF_MEMORY, anything else as ILP_STATUS_DEVICE_ERROR.
    void throw_if_failed(const std::string& what);
    // Forgets any error recorded so far.
    void clear();

private:
    // Embree may call it from its build threads: code_ and message_ are guarded by mutex_.
    static void on_error(void* user, RTCError code, const char* text);
    RTCDevice device_ = nullptr;
    std::mutex mutex_;
    RTCError code_ = RTC_ERROR_NONE;
    std::string message_;
};

// The committed BVH of a descriptor's triangles (one geometry, build quality high: built once,
// traversed by billions of rays). Occlusion and hits are two-sided, as the ABI asks.
class TriangleScene {
public:
    TriangleScene(Device& device, const ilp_scene_desc& desc);
    ~TriangleScene();
    TriangleScene(const TriangleScene&) = delete;
    TriangleScene& operator=(const TriangleScene&) = delete;

    RTCScene handle() const { return scene_; }

private:
    RTCScene scene_ = nullptr;
};

// True when nothing in `scene` blocks the ray from `origin` along the unit direction (dx, dy, dz)
// between tnear and tfar: one rtcOccluded1 ray.
inline bool unoccluded(RTCScene scene, RTCIntersectContext& context, const float origin[3], float dx, float dy,
                       float dz, float tnear, float tfar) {
    RTCRay ray;
    ray.org_x = origin[0];
    ray.org_y = origin[1];
    ray.org_z = origin[2];
    ray.dir_x = dx;
    ray.dir_y = dy;
    ray.dir_z = dz;
    ray.tnear = tnear;
    ray.tfar = tfar;
    ray.time = 0.0f;
    ray.mask = 0xFFFFFFFFu;
    ray.id = 0;
    ray.flags = 0;
    rtcOccluded1(scene, &context, &ray);
    return !(ray.tfar < 0.0f);  // Embree marks an occluded ray with tfar = -inf
}

// The first surface along the unit direction `dir` from `origin` (t from 0 to infinity): one
// rtcIntersect1 ray. `found` is false when the ray escapes.
struct Hit {
    bool found = false;
    unsigned triangle = 0;  // primitive index: the descriptor's triangle
    float t = 0.0f;         // distance along dir
};
inline Hit closest_hit(RTCScene scene, RTCIntersectContext& context, const float origin[3], const float dir[3]) {
    RTCRayHit rh;
    rh.ray.org_x = origin[0];
    rh.ray.org_y = origin[1];
    rh.ray.org_z = origin[2];
    rh.ray.dir_x = dir[0];
    rh.ray.dir_y = dir[1];
    rh.ray.dir_z = dir[2];
    rh.ray.tnear = 0.0f;
    rh.ray.tfar = std::numeric_limits<float>::infinity();
    rh.ray.time = 0.0f;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, &context, &rh);
    Hit hit;
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return hit;
    hit.found = true;
    hit.triangle = rh.hit.primID;
    hit.t = rh.ray.tfar;
    return hit;
}

}  // namespace ilp::embree
