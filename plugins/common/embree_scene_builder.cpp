#include "embree_scene_builder.hpp"

#include <algorithm>
#include <cstdint>
#include <mutex>
#include <utility>

#include "ilp/plugin_failure.hpp"

namespace ilp::embree {

Device::Device(const char* config) {
    device_ = rtcNewDevice(config);
    if (!device_)
        throw plugin::Failure(ILP_STATUS_DEVICE_ERROR, "Embree: rtcNewDevice failed (error " +
                                                           std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) +
                                                           ")");
    rtcSetDeviceErrorFunction(device_, &Device::on_error, this);
}

Device::~Device() {
    if (device_) rtcReleaseDevice(device_);
}

void Device::on_error(void* user, RTCError code, const char* text) {
    auto* self = static_cast<Device*>(user);
    std::string message = "Embree error " + std::to_string(static_cast<int>(code)) + ": " + (text ? text : "");
    std::lock_guard<std::mutex> lock(self->mutex_);
    self->code_ = code;
    self->message_ = std::move(message);
}

void Device::throw_if_failed(const std::string& what) {
    RTCError code = rtcGetDeviceError(device_);  // reading it clears it
    std::string recorded;
    {
        std::lock_guard<std::mutex> lock(mutex_);
        if (code == RTC_ERROR_NONE) code = code_;
        recorded.swap(message_);
        code_ = RTC_ERROR_NONE;
    }
    const std::string message = recorded.empty() ? "Embree error " + std::to_string(static_cast<int>(code)) : recorded;
    const bool failed = code != RTC_ERROR_NONE || !recorded.empty();
    if (failed)
        throw plugin::Failure(code == RTC_ERROR_OUT_OF_MEMORY ? ILP_STATUS_OUT_OF_MEMORY : ILP_STATUS_DEVICE_ERROR,
                              what + ": " + message);
}

void Device::clear() {
    rtcGetDeviceError(device_);
    std::lock_guard<std::mutex> lock(mutex_);
    code_ = RTC_ERROR_NONE;
    message_.clear();
}

TriangleScene::TriangleScene(Device& device, const ilp_scene_desc& desc) {
    device.clear();  // an error left by an earlier call is not this scene's
    RTCDevice d = device.handle();
    RTCScene scene = rtcNewScene(d);
    RTCGeometry geom = rtcNewGeometry(d, RTC_GEOMETRY_TYPE_TRIANGLE);
    // Embree-allocated buffers carry the padding its SIMD loads need past the last vertex.
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), desc.vertex_count));
    auto* ix = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                              3 * sizeof(uint32_t), desc.triangle_count));
    if (v && ix) {
        std::copy(desc.positions, desc.positions + 3 * desc.vertex_count, v);
        std::copy(desc.indices, desc.indices + 3 * desc.triangle_count, ix);
        rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
        rtcCommitGeometry(geom);
        rtcAttachGeometry(scene, geom);
        rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
        rtcCommitScene(scene);
    }
    rtcReleaseGeometry(geom);
    try {
        device.throw_if_failed("set_scene: building the BVH failed");
        if (!v || !ix) throw plugin::Failure(ILP_STATUS_OUT_OF_MEMORY, "set_scene: Embree could not allocate the geometry buffers");
    } catch (...) {
        rtcReleaseScene(scene);
        throw;
    }
    scene_ = scene;
}

TriangleScene::~TriangleScene() {
    if (scene_) rtcReleaseScene(scene_);
}

}  // namespace ilp::embree
