#include "embree_scene.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "ilp/plugin.hpp"

namespace ilp::pathtrace {

EmbreeScene::EmbreeScene(const ilp_scene_desc& desc, unsigned threads) {
    if (desc.triangle_count == 0 || !desc.positions || !desc.indices)
        throw plugin::Failure(ILP_STATUS_INVALID_ARGUMENT, "set_scene: the scene has no triangles");
    if (!desc.albedo)
        throw plugin::Failure(ILP_STATUS_INVALID_ARGUMENT,
                              "set_scene: albedo is NULL (pathtrace needs 3 floats per triangle)");
    const size_t nv = desc.vertex_count, nt = desc.triangle_count;

    // Validate and derive everything before touching Embree, so a refusal leaks nothing.
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < nv; ++i)
        for (int c = 0; c < 3; ++c) {
            float x = desc.positions[3 * i + c];
            if (!std::isfinite(x))
                throw plugin::Failure(ILP_STATUS_INVALID_ARGUMENT,
                                      "set_scene: vertex " + std::to_string(i) + " is not finite");
            lo[c] = std::min(lo[c], x);
            hi[c] = std::max(hi[c], x);
        }
    normals_.resize(nt);
    albedo_.resize(nt);
    for (size_t t = 0; t < nt; ++t) {
        const uint32_t* tri = desc.indices + 3 * t;
        if (tri[0] >= nv || tri[1] >= nv || tri[2] >= nv)
            throw plugin::Failure(ILP_STATUS_INVALID_ARGUMENT,
                                  "set_scene: triangle " + std::to_string(t) +
                                      " indexes a vertex past vertex_count");
        const float* pa = desc.positions + 3 * tri[0];
        const float* pb = desc.positions + 3 * tri[1];
        const float* pc = desc.positions + 3 * tri[2];
        float e1[3] = {pb[0] - pa[0], pb[1] - pa[1], pb[2] - pa[2]};
        float e2[3] = {pc[0] - pa[0], pc[1] - pa[1], pc[2] - pa[2]};
        float n[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2],
                      e1[0] * e2[1] - e1[1] * e2[0]};
        float len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        // A degenerate triangle keeps a zero normal: a path that hits it ends there.
        normals_[t] = len > 0 ? Float3{n[0] / len, n[1] / len, n[2] / len} : Float3{0, 0, 0};
        for (int k = 0; k < 3; ++k) {
            float r = desc.albedo[3 * t + k];
            if (!(r >= 0.0f && r <= 1.0f))
                throw plugin::Failure(ILP_STATUS_INVALID_ARGUMENT,
                                      "set_scene: albedo of triangle " + std::to_string(t) +
                                          " is outside [0, 1] (it would create energy)");
            albedo_[t][k] = r;
        }
    }
    float diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                           (hi[2] - lo[2]) * (hi[2] - lo[2]));
    offset_ = std::max(1e-5f * diag, 1e-7f);

    std::string config = "threads=" + std::to_string(threads);
    device_ = rtcNewDevice(config.c_str());
    if (!device_) throw plugin::Failure(ILP_STATUS_DEVICE_ERROR, "Embree: rtcNewDevice failed");
    RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0,
                                                          RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
    auto* ix = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
        geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), nt));
    if (v && ix) {
        std::copy(desc.positions, desc.positions + 3 * nv, v);
        std::copy(desc.indices, desc.indices + 3 * nt, ix);
        // The same build quality as estimator_direct: the BVH is built once and traversed by
        // billions of rays.
        rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
        rtcCommitGeometry(geom);
        scene_ = rtcNewScene(device_);
        rtcAttachGeometry(scene_, geom);
        rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_HIGH);
        rtcCommitScene(scene_);
    }
    rtcReleaseGeometry(geom);
    RTCError code = rtcGetDeviceError(device_);
    if (!v || !ix || code != RTC_ERROR_NONE) {
        if (scene_) rtcReleaseScene(scene_);
        rtcReleaseDevice(device_);
        throw plugin::Failure(code == RTC_ERROR_OUT_OF_MEMORY || !v || !ix
                                  ? ILP_STATUS_OUT_OF_MEMORY
                                  : ILP_STATUS_DEVICE_ERROR,
                              "Embree: building the BVH failed (error " +
                                  std::to_string(static_cast<int>(code)) + ")");
    }
}

EmbreeScene::~EmbreeScene() {
    if (scene_) rtcReleaseScene(scene_);
    if (device_) rtcReleaseDevice(device_);
}

}  // namespace ilp::pathtrace
