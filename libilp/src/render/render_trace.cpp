// Primary visibility: one ray per pixel centre through Embree, nothing else. Shading is the
// estimator's business, so this file never looks at lights.
#include <algorithm>
#include <cmath>
#include <limits>

#include "parallel/parallel_for.hpp"
#include "ilp/render.hpp"
#include "ilp/scene.hpp"
#include "render/camera_frame.hpp"
#include "render/renderer_impl.hpp"

namespace ilp {

Renderer::Renderer(const Scene& scene) : scene_(scene), impl_(std::make_unique<Impl>(scene)) {
    // Far enough off the surface that the estimator's shadow rays do not hit the surface they
    // start on, close enough (0.01 % of the scene) not to see past thin walls.
    offset_ = std::max(1e-4f * length(scene.bounds().extent()), 4.0f * impl_->rays.epsilon());
}

Renderer::~Renderer() = default;

SurfaceBuffer Renderer::trace(const Camera& camera) const {
    SurfaceBuffer b;
    b.width = camera.width;
    b.height = camera.height;
    const size_t n = size_t(camera.width) * size_t(camera.height);
    b.triangle.assign(n, -1);
    b.position.assign(n, Vec3{});
    b.normal.assign(n, Vec3{});
    b.facing.assign(n, 0.0f);
    b.u.assign(n, 0.0f);
    b.v.assign(n, 0.0f);
    const ilp::render::CameraFrame frame(camera);
    const geometry::RayScene& rays = impl_->rays;
    parallel::parallel_chunks(n, 1024, [&](size_t begin, size_t end) {
        for (size_t i = begin; i < end; ++i) {
            const float px = float(i % size_t(camera.width)) + 0.5f;
            const float py = float(i / size_t(camera.width)) + 0.5f;
            Vec3 o, d;
            frame.ray(camera, px, py, o, d);
            float t0 = 0.0f, t1 = std::numeric_limits<float>::infinity();
            if (!ilp::render::cut_interval(camera, o, d, t0, t1)) continue;
            auto hit = rays.intersect(o, d, t0, t1);
            if (!hit) continue;
            Vec3 nrm = scene_.triangle_normal(hit->triangle);
            float c = dot(nrm, d);
            if (c > 0) nrm = -nrm;
            b.triangle[i] = int32_t(hit->triangle);
            b.position[i] = o + d * hit->distance;
            b.normal[i] = nrm;
            b.facing[i] = std::fabs(c);
            b.u[i] = hit->u;
            b.v[i] = hit->v;
        }
    });
    return b;
}

bool Renderer::visible(const Camera& camera, Vec3 point) const {
    const ilp::render::CameraFrame frame(camera);
    Vec3 o, d;
    float t_point;
    if (camera.orthographic) {
        d = frame.forward;
        t_point = dot(point - camera.position, d);
        o = point - d * t_point;
    } else {
        o = camera.position;
        t_point = length(point - o);
        if (t_point <= 0) return true;
        d = (point - o) / t_point;
    }
    float t0 = 0.0f, t1 = t_point - offset_;
    if (t1 <= 0) return true;
    if (!ilp::render::cut_interval(camera, o, d, t0, t1)) return true;  // all of it is cut away
    return !impl_->rays.intersect(o, d, t0, t1).has_value();
}

}  // namespace ilp
