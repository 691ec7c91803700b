// Cameras: user-given, the automatic "dollhouse" view and the architect's plan.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "ilp/error.hpp"
#include "ilp/render.hpp"
#include "ilp/scene.hpp"
#include "render/camera_frame.hpp"

namespace ilp {
namespace render {

namespace {
constexpr float kPi = 3.14159265358979f;
}

CameraFrame::CameraFrame(const Camera& c) {
    forward = normalize(c.look_at - c.position);
    if (length(forward) == 0) forward = {0, 0, -1};
    Vec3 u = normalize(c.up);
    // An up along the view direction leaves the image's roll undefined: pick any perpendicular.
    if (std::fabs(dot(u, forward)) > 0.999f)
        u = std::fabs(forward.y) < 0.9f ? Vec3{0, 1, 0} : Vec3{0, 0, -1};
    right = normalize(cross(forward, u));
    up = cross(right, forward);
    tan_half = std::tan(0.5f * std::clamp(c.fov_deg, 1.0f, 179.0f) * kPi / 180.0f);
    aspect = c.height > 0 ? float(c.width) / float(c.height) : 1.0f;
}

void CameraFrame::ray(const Camera& c, float px, float py, Vec3& origin, Vec3& direction) const {
    const float x = 2.0f * px / float(c.width) - 1.0f;
    const float y = 1.0f - 2.0f * py / float(c.height);
    if (c.orthographic) {
        const float h = 0.5f * c.ortho_height;
        origin = c.position + right * (x * h * aspect) + up * (y * h);
        direction = forward;
    } else {
        origin = c.position;
        direction = normalize(forward + right * (x * tan_half * aspect) + up * (y * tan_half));
    }
}

bool cut_interval(const Camera& c, Vec3 origin, Vec3 direction, float& t_near, float& t_far) {
    if (!c.cut_height) return true;
    const Vec3 cu = normalize(c.cut_up);
    // A surface lying exactly at the cut (a flat scene's plan) stays in: a hair of tolerance.
    const float cut = *c.cut_height + 1e-5f * std::max(1.0f, std::fabs(*c.cut_height));
    const float h0 = dot(origin, cu), dh = dot(direction, cu);
    if (std::fabs(dh) < 1e-12f) return h0 <= cut;
    const float t_cut = (cut - h0) / dh;
    if (dh < 0)
        t_near = std::max(t_near, t_cut);
    else
        t_far = std::min(t_far, t_cut);
    return t_near < t_far;
}

}  // namespace render

namespace {

// Two horizontal axes for a scene: `a` along the file axis most perpendicular to up, `b` = up × a.
void horizontal_axes(Vec3 up, Vec3& a, Vec3& b) {
    const Vec3 axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    int best = 0;
    for (int i = 1; i < 3; ++i)
        if (std::fabs(dot(axes[i], up)) < std::fabs(dot(axes[best], up)) - 1e-6f) best = i;
    a = normalize(axes[best] - up * dot(axes[best], up));
    b = cross(up, a);
}

void corners(const Bounds& bb, Vec3 out[8]) {
    for (int i = 0; i < 8; ++i)
        out[i] = {(i & 1) ? bb.hi.x : bb.lo.x, (i & 2) ? bb.hi.y : bb.lo.y, (i & 4) ? bb.hi.z : bb.lo.z};
}

void height_range(const Scene& scene, float& lo, float& hi) {
    Vec3 c[8];
    corners(scene.bounds(), c);
    lo = INFINITY;
    hi = -INFINITY;
    for (const Vec3& p : c) {
        lo = std::min(lo, dot(p, scene.up()));
        hi = std::max(hi, dot(p, scene.up()));
    }
}

void check_size(int width, int height, const std::string& what) {
    if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
        throw Error(what + ": image size " + std::to_string(width) + "x" + std::to_string(height) +
                    " must be between 1 and 16384 in each direction");
}

}  // namespace

Camera auto_camera(const Scene& scene, int width, int height, float cut_fraction) {
    check_size(width, height, "auto camera");
    Camera c;
    c.width = width;
    c.height = height;
    c.fov_deg = 50.0f;
    const Vec3 up = scene.up();
    Vec3 a, b;
    horizontal_axes(up, a, b);
    float lo, hi;
    height_range(scene, lo, hi);
    c.cut_up = up;
    c.cut_height = lo + std::clamp(cut_fraction, 0.0f, 1.0f) * (hi - lo);

    // Look at the middle of what is left after the cut, from above a corner (about 60° down, so
    // that walls hide little of the floors),
    // far enough that the box's bounding sphere fits the narrower field of view.
    Bounds bb = scene.bounds();
    Vec3 centre = bb.center();
    centre = centre + up * ((lo + 0.5f * (*c.cut_height - lo)) - dot(centre, up));
    const float radius = 0.5f * length(bb.extent());
    const Vec3 dir = normalize(a * -0.55f + b * -0.75f + up * 1.6f);
    const float tan_v = std::tan(0.5f * c.fov_deg * 3.14159265f / 180.0f);
    const float half = std::min(std::atan(tan_v), std::atan(tan_v * float(width) / float(height)));
    // The sphere overestimates a flat floor plan's projection: 0.8 frames it without wasted border.
    const float dist = 0.8f * radius / std::sin(half);
    c.position = centre + dir * dist;
    c.look_at = centre;
    c.up = up;
    return c;
}

Camera plan_camera(const Scene& scene, int width, int height, float cut_fraction) {
    if (width <= 0) check_size(width, 1, "plan camera");
    const Vec3 up = scene.up();
    Vec3 a, b;
    horizontal_axes(up, a, b);
    Camera c;
    c.orthographic = true;
    c.up = b;  // for +Y up: x to the right, −z up the page (the usual top view of an OBJ)
    Vec3 cs[8];
    corners(scene.bounds(), cs);
    const Vec3 right = cross(-up, b);
    float r0 = INFINITY, r1 = -INFINITY, u0 = INFINITY, u1 = -INFINITY;
    for (const Vec3& p : cs) {
        r0 = std::min(r0, dot(p, right));
        r1 = std::max(r1, dot(p, right));
        u0 = std::min(u0, dot(p, b));
        u1 = std::max(u1, dot(p, b));
    }
    const float margin = 0.04f;
    const float er = std::max(r1 - r0, 1e-6f) * (1 + 2 * margin), eu = std::max(u1 - u0, 1e-6f) * (1 + 2 * margin);
    if (height <= 0) height = std::max(1, int(std::lround(float(width) * eu / er)));
    check_size(width, height, "plan camera");
    c.width = width;
    c.height = height;
    c.ortho_height = std::max(eu, er * float(height) / float(width));
    float lo, hi;
    height_range(scene, lo, hi);
    c.cut_up = up;
    c.cut_height = lo + std::clamp(cut_fraction, 0.0f, 1.0f) * (hi - lo);
    const Vec3 mid = right * (0.5f * (r0 + r1)) + b * (0.5f * (u0 + u1));
    c.position = mid + up * (hi + 1.0f + (hi - lo));
    c.look_at = mid + up * lo;
    return c;
}

Camera parse_camera(const std::string& text, const Scene& scene, int width, int height,
                    const std::string& context) {
    check_size(width, height, context);
    std::vector<float> v;
    std::stringstream ss(text);
    std::string item;
    while (std::getline(ss, item, ',')) {
        try {
            size_t used = 0;
            float f = std::stof(item, &used);
            while (used < item.size() && std::isspace(static_cast<unsigned char>(item[used]))) ++used;
            if (used != item.size() || !std::isfinite(f)) throw std::invalid_argument(item);
            v.push_back(f);
        } catch (const std::exception&) {
            throw Error(context + ": field " + std::to_string(v.size() + 1) + " ('" + item +
                        "') is not a number; expected px,py,pz,lx,ly,lz,fov");
        }
    }
    if (v.size() != 7)
        throw Error(context + ": expected 7 numbers px,py,pz,lx,ly,lz,fov, got " + std::to_string(v.size()));
    // The ray tracer refuses (asserts on) ray origins beyond about 1.8e18: the scene's own limit.
    for (int k = 0; k < 6; ++k)
        if (std::fabs(v[size_t(k)]) > 1e18f) {
            char value[32];
            std::snprintf(value, sizeof value, "%g", double(v[size_t(k)]));
            throw Error(context + ": field " + std::to_string(k + 1) + " (" + value +
                        ") lies beyond +-1e18 scene units; expected px,py,pz,lx,ly,lz,fov in the scene's units");
        }
    Camera c;
    c.position = {v[0], v[1], v[2]};
    c.look_at = {v[3], v[4], v[5]};
    c.fov_deg = v[6];
    if (!(c.fov_deg > 0 && c.fov_deg < 180))
        throw Error(context + ": field 7 (fov) must be between 0 and 180 degrees, got " + std::to_string(v[6]));
    if (length(c.look_at - c.position) == 0)
        throw Error(context + ": the camera position and look-at point coincide");
    c.up = scene.up();
    c.width = width;
    c.height = height;
    return c;
}

ProjectedPoint project(const Camera& camera, Vec3 point) {
    ilp::render::CameraFrame f(camera);
    const Vec3 d = point - camera.position;
    ProjectedPoint p;
    p.depth = dot(d, f.forward);
    float x, y;
    if (camera.orthographic) {
        const float h = 0.5f * camera.ortho_height;
        x = dot(d, f.right) / (h * f.aspect);
        y = dot(d, f.up) / h;
        p.in_front = true;
    } else {
        p.in_front = p.depth > 0;
        const float z = std::max(p.depth, 1e-12f);
        x = dot(d, f.right) / (z * f.tan_half * f.aspect);
        y = dot(d, f.up) / (z * f.tan_half);
    }
    p.x = 0.5f * (x + 1.0f) * float(camera.width);
    p.y = 0.5f * (1.0f - y) * float(camera.height);
    return p;
}

}  // namespace ilp
