#include "embree_scene.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "ilp/plugin.hpp"

namespace ilp::pathtrace {

namespace {

// The one thing pathtrace needs beyond the SDK's checks (ilp/plugin_descriptors.hpp): albedo.
const ilp_scene_desc& with_albedo(const ilp_scene_desc& desc) {
    if (!desc.albedo)
        throw plugin::Failure(ILP_STATUS_INVALID_ARGUMENT,
                              "set_scene: scene.albedo is NULL (pathtrace needs 3 floats per triangle)");
    return desc;
}

}  // namespace

EmbreeScene::EmbreeScene(const ilp_scene_desc& desc, unsigned threads)
    : device_(("threads=" + std::to_string(threads)).c_str()), bvh_(device_, with_albedo(desc)) {
    const size_t nv = desc.vertex_count, nt = desc.triangle_count;
    float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (size_t i = 0; i < nv; ++i)
        for (int c = 0; c < 3; ++c) {
            lo[c] = std::min(lo[c], desc.positions[3 * i + c]);
            hi[c] = std::max(hi[c], desc.positions[3 * i + c]);
        }
    normals_.resize(nt);
    albedo_.resize(nt);
    for (size_t t = 0; t < nt; ++t) {
        const uint32_t* tri = desc.indices + 3 * t;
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
        for (int k = 0; k < 3; ++k) albedo_[t][k] = desc.albedo[3 * t + k];
    }
    float diag = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) + (hi[1] - lo[1]) * (hi[1] - lo[1]) +
                           (hi[2] - lo[2]) * (hi[2] - lo[2]));
    offset_ = std::max(1e-5f * diag, 1e-7f);
}

}  // namespace ilp::pathtrace
