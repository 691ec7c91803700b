// Scene invariants and queries. File formats live in scene_load.cpp and the readers beside it.
#include "ilp/scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "ilp/error.hpp"

namespace ilp {

namespace {

// Embree refuses ray origins beyond about +-1.8e18 (an assertion in its debug builds, wrong
// answers in release ones), and every float length, area and dot product downstream must stay
// finite: 1e18 keeps (2e18)^2 * 3 inside float. A scene this large is a unit mistake anyway.
constexpr float kMaxCoordinate = 1e18f;

// Edge cross product in double: in float it overflows for coordinates above ~1e19 and loses
// the normal of long thin triangles well before that.
void cross_double(const Vec3& a, const Vec3& b, const Vec3& c, double n[3]) {
    const double u[3] = {double(b.x) - a.x, double(b.y) - a.y, double(b.z) - a.z};
    const double v[3] = {double(c.x) - a.x, double(c.y) - a.y, double(c.z) - a.z};
    n[0] = u[1] * v[2] - u[2] * v[1];
    n[1] = u[2] * v[0] - u[0] * v[2];
    n[2] = u[0] * v[1] - u[1] * v[0];
}

}  // namespace

Vec3 up_vector(UpAxis axis) {
    switch (axis) {
        case UpAxis::X: return {1, 0, 0};
        case UpAxis::Y: return {0, 1, 0};
        case UpAxis::Z: return {0, 0, 1};
        case UpAxis::NegX: return {-1, 0, 0};
        case UpAxis::NegY: return {0, -1, 0};
        case UpAxis::NegZ: return {0, 0, -1};
    }
    return {0, 1, 0};
}

UpAxis parse_up_axis(const std::string& text) {
    std::string t = text;
    bool negative = false;
    if (!t.empty() && (t[0] == '+' || t[0] == '-')) {
        negative = t[0] == '-';
        t = t.substr(1);
    }
    if (t == "x" || t == "X") return negative ? UpAxis::NegX : UpAxis::X;
    if (t == "y" || t == "Y") return negative ? UpAxis::NegY : UpAxis::Y;
    if (t == "z" || t == "Z") return negative ? UpAxis::NegZ : UpAxis::Z;
    throw Error("unknown axis '" + text + "' (expected x, y, z, -x, -y or -z)");
}

Scene Scene::from_triangles(std::vector<Vec3> positions, std::vector<Triangle> triangles,
                            std::vector<Material> materials, std::vector<std::string> groups,
                            std::vector<Rgb> vertex_colors, UpAxis up, std::string source) {
    Scene s;
    s.positions_ = std::move(positions);
    s.triangles_ = std::move(triangles);
    s.materials_ = std::move(materials);
    s.groups_ = std::move(groups);
    s.vertex_colors_ = std::move(vertex_colors);
    s.up_ = up_vector(up);
    s.source_ = std::move(source);
    s.finalize();
    return s;
}

void Scene::finalize() {
    if (materials_.empty()) materials_.push_back(Material{"default", Rgb(0.8f)});
    if (groups_.empty()) groups_.push_back("default");
    if (triangles_.empty()) throw Error(source_, 0, "the scene has no triangles");
    if (!vertex_colors_.empty() && vertex_colors_.size() != positions_.size())
        throw Error(source_, 0,
                    "vertex colours: " + std::to_string(vertex_colors_.size()) + " colours for " +
                        std::to_string(positions_.size()) + " vertices");
    bounds_ = Bounds{};
    for (size_t i = 0; i < positions_.size(); ++i) {
        const Vec3& p = positions_[i];
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw Error(source_, 0, "vertex " + std::to_string(i + 1) + " has a non-finite coordinate");
        const float m = std::max({std::fabs(p.x), std::fabs(p.y), std::fabs(p.z)});
        if (m > kMaxCoordinate) {
            char buf[256];
            std::snprintf(buf, sizeof buf,
                          "vertex %zu has a coordinate of magnitude %g, beyond the supported %g scene units "
                          "(check the file's units or the scale option)",
                          i + 1, double(m), double(kMaxCoordinate));
            throw Error(source_, 0, buf);
        }
    }
    for (size_t t = 0; t < triangles_.size(); ++t) {
        const Triangle& tri = triangles_[t];
        for (uint32_t v : tri.v) {
            if (v >= positions_.size())
                throw Error(source_, 0, "triangle " + std::to_string(t) + " refers to vertex " +
                                            std::to_string(v + 1) + " of " +
                                            std::to_string(positions_.size()));
            bounds_.extend(positions_[v]);
        }
        if (tri.material >= materials_.size() || tri.group >= groups_.size())
            throw Error(source_, 0, "triangle " + std::to_string(t) + " has a bad material or group index");
    }
    for (const Material& m : materials_) {
        for (int c = 0; c < 3; ++c)
            if (!(m.albedo[c] >= 0.0f && m.albedo[c] <= 1.0f))
                throw Error(source_, 0, "material '" + m.name + "': albedo outside [0, 1]");
    }
}

Vec3 Scene::triangle_normal(size_t t) const {
    const Triangle& tri = triangles_[t];
    double n[3];
    cross_double(positions_[tri.v[0]], positions_[tri.v[1]], positions_[tri.v[2]], n);
    const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (!(l > 0)) return Vec3{};
    return Vec3{float(n[0] / l), float(n[1] / l), float(n[2] / l)};
}

float Scene::triangle_area(size_t t) const {
    const Triangle& tri = triangles_[t];
    double n[3];
    cross_double(positions_[tri.v[0]], positions_[tri.v[1]], positions_[tri.v[2]], n);
    return float(0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]));
}

int Scene::find_material(const std::string& name) const {
    for (size_t i = 0; i < materials_.size(); ++i)
        if (materials_[i].name == name) return static_cast<int>(i);
    return -1;
}

int Scene::find_group(const std::string& name) const {
    for (size_t i = 0; i < groups_.size(); ++i)
        if (groups_[i] == name) return static_cast<int>(i);
    return -1;
}

}  // namespace ilp
