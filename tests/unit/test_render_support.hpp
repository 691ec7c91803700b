// Shared by the render/plot/gltf/report tests: an exact direct-light estimator (closed form
// E = cos / (4π d²) with Embree shadow rays) so the output code is checked against physics that
// does not depend on any plugin, and small in-memory scenes.
#pragma once
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "geometry/ray_scene.hpp"
#include "ilp/estimator.hpp"
#include "ilp/scene.hpp"

namespace ilp_test {

constexpr double kPi = 3.14159265358979323846;

class ExactDirect : public ilp::RadianceEstimator {
public:
    const ilp::EstimatorInfo& info() const override { return info_; }
    void set_scene(const ilp::Scene& scene) override { rays_ = std::make_unique<ilp::geometry::RayScene>(scene); }
    void set_sensors(const std::vector<ilp::SensorPoint>& s) override {
        sensors_ = s;
        ++set_sensor_calls;
    }
    size_t sensor_count() const override { return sensors_.size(); }
    void estimate(const ilp::Vec3* lights, size_t n, size_t b, size_t e, float* out, float* err) override {
        for (size_t l = 0; l < n; ++l)
            for (size_t s = b; s < e; ++s) {
                const double v = irradiance(lights[l], sensors_[s]);
                for (int c = 0; c < 3; ++c) out[((l * (e - b)) + (s - b)) * 3 + c] = float(v);
                if (err)
                    for (int c = 0; c < 3; ++c) err[((l * (e - b)) + (s - b)) * 3 + c] = 0;
            }
    }
    // Unit-flux irradiance, double precision: the tests' reference as well.
    double irradiance(ilp::Vec3 light, const ilp::SensorPoint& p) const {
        const double wx = light.x - p.position.x, wy = light.y - p.position.y, wz = light.z - p.position.z;
        const double d2 = wx * wx + wy * wy + wz * wz;
        const double c = (p.normal.x * wx + p.normal.y * wy + p.normal.z * wz) / std::sqrt(d2);
        if (c <= 0) return 0;
        if (rays_ && rays_->occluded(p.position, light, 1e-4f)) return 0;
        return c / (4.0 * kPi * d2);
    }
    int set_sensor_calls = 0;

private:
    ilp::EstimatorInfo info_{"exact-direct", "1", "test reference", 0, 0, "", ""};
    std::unique_ptr<ilp::geometry::RayScene> rays_;
    std::vector<ilp::SensorPoint> sensors_;
};

// Axis-aligned quad at height y (normal +y by winding), appended to p/t with material m, group g.
inline void add_floor_quad(std::vector<ilp::Vec3>& p, std::vector<ilp::Triangle>& t, float x0, float z0,
                           float x1, float z1, float y, uint32_t m, uint32_t g) {
    const uint32_t b = uint32_t(p.size());
    p.insert(p.end(), {{x0, y, z0}, {x1, y, z0}, {x1, y, z1}, {x0, y, z1}});
    t.push_back({{b, b + 2, b + 1}, m, g});
    t.push_back({{b, b + 3, b + 2}, m, g});
}

// A 10 m × 10 m floor (material "floor", group "floor") made of 1 m tiles, and optionally a
// box-shaped room around it (walls + ceiling at 3 m, material "wall").
inline ilp::Scene floor_scene(bool room = false) {
    std::vector<ilp::Vec3> p;
    std::vector<ilp::Triangle> t;
    for (int i = 0; i < 10; ++i)
        for (int j = 0; j < 10; ++j)
            add_floor_quad(p, t, -5.0f + float(i), -5.0f + float(j), -4.0f + float(i), -4.0f + float(j), 0.0f, 0, 0);
    if (room) {
        add_floor_quad(p, t, -5, -5, 5, 5, 3.0f, 1, 1);  // ceiling
        auto wall = [&](ilp::Vec3 a, ilp::Vec3 b, ilp::Vec3 c, ilp::Vec3 d) {
            const uint32_t k = uint32_t(p.size());
            p.insert(p.end(), {a, b, c, d});
            t.push_back({{k, k + 1, k + 2}, 1, 2});
            t.push_back({{k, k + 2, k + 3}, 1, 2});
        };
        wall({-5, 0, -5}, {5, 0, -5}, {5, 3, -5}, {-5, 3, -5});
        wall({-5, 0, 5}, {5, 0, 5}, {5, 3, 5}, {-5, 3, 5});
        wall({-5, 0, -5}, {-5, 0, 5}, {-5, 3, 5}, {-5, 3, -5});
        wall({5, 0, -5}, {5, 0, 5}, {5, 3, 5}, {5, 3, -5});
    }
    std::vector<ilp::Material> mats = {{"floor", {0.6f, 0.45f, 0.3f}}, {"wall", {0.8f, 0.8f, 0.8f}}};
    return ilp::Scene::from_triangles(p, t, mats, {"floor", "ceiling", "walls"});
}

}  // namespace ilp_test
