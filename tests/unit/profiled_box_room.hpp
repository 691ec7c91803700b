// A test fixture shared by the luminaire and requirements solver tests: a closed 6 x 4 x 2.5 m box
// room, an estimator that is exact inside it (unoccluded irradiance through each light's
// emission profile), and axially symmetric cos^n fixtures mounted on its ceiling.
#pragma once
#include <cmath>
#include <string>
#include <vector>

#include "ilp/emission.hpp"
#include "ilp/estimator.hpp"
#include "ilp/luminaire.hpp"
#include "ilp/scene.hpp"
#include "ilp/sensor.hpp"

namespace ilp_test {

using namespace ilp;

constexpr double kLumPi = 3.14159265358979323846;

// Unoccluded irradiance with per-light profiles (exact inside a convex room).
class BoxRoomProfiledEstimator : public RadianceEstimator {
public:
    BoxRoomProfiledEstimator() {
        info_.name = "box-room-profiled";
        info_.capabilities = ILP_CAP_EMISSION_PROFILES;
    }
    const EstimatorInfo& info() const override { return info_; }
    void set_scene(const Scene&) override {}
    void set_sensors(const std::vector<SensorPoint>& s) override { sensors_ = s; }
    size_t sensor_count() const override { return sensors_.size(); }
    void set_profiles(const std::vector<EmissionProfile>& p) override { profiles_ = p; }
    void estimate(const Vec3* lights, size_t light_count, size_t b, size_t e, float* out, float* err) override {
        std::vector<LightEmission> iso(light_count);
        estimate_emission(lights, iso.data(), light_count, b, e, out, err);
    }
    void estimate_emission(const Vec3* lights, const LightEmission* emission, size_t light_count, size_t b,
                           size_t e, float* out, float* err) override {
        const size_t n = e - b;
        for (size_t l = 0; l < light_count; ++l)
            for (size_t s = 0; s < n; ++s) {
                const SensorPoint& p = sensors_[b + s];
                const Vec3 d = p.position - lights[l];
                const float d2 = dot(d, d), dist = std::sqrt(d2);
                const Vec3 dir = d * (1.0f / dist);
                const float cosine = -dot(dir, p.normal);
                float v = 0;
                if (cosine > 0) {
                    const LightEmission& em = emission[l];
                    const float intensity = em.profile == LightEmission::kIsotropic
                                                ? float(1.0 / (4 * kLumPi))
                                                : profiles_.at(em.profile).toward(dir, em.nadir, em.c0);
                    v = intensity * cosine / d2;
                }
                for (int c = 0; c < 3; ++c) {
                    out[(l * n + s) * 3 + size_t(c)] = v;
                    if (err) err[(l * n + s) * 3 + size_t(c)] = 0;
                }
            }
    }

private:
    EstimatorInfo info_;
    std::vector<SensorPoint> sensors_;
    std::vector<EmissionProfile> profiles_;
};

// A 6 x 4 m room, 2.5 m high (y up): floor, ceiling and walls as their own materials.
inline Scene lum_box_room() {
    const float X = 6, Y = 2.5f, Z = 4;
    std::vector<Vec3> v = {{0, 0, 0}, {X, 0, 0}, {X, 0, Z}, {0, 0, Z}, {0, Y, 0}, {X, Y, 0}, {X, Y, Z}, {0, Y, Z}};
    std::vector<Triangle> t;
    auto quad = [&](uint32_t a, uint32_t b, uint32_t c, uint32_t d, uint32_t m) {
        t.push_back({{a, b, c}, m, 0});
        t.push_back({{a, c, d}, m, 0});
    };
    quad(0, 3, 2, 1, 0);  // floor, normal +y
    quad(4, 5, 6, 7, 1);  // ceiling, normal -y
    quad(0, 1, 5, 4, 2);
    quad(1, 2, 6, 5, 2);
    quad(2, 3, 7, 6, 2);
    quad(3, 0, 4, 7, 2);
    return Scene::from_triangles(v, t, {{"floor", {0.5f, 0.5f, 0.5f}}, {"ceiling", {0.8f, 0.8f, 0.8f}},
                                        {"wall", {0.6f, 0.6f, 0.6f}}},
                                 {"room"});
}

// An axially symmetric fixture: I(gamma) = flux * (n + 1) / (2 pi) cos^n(gamma) below the
// horizon, 0 above (integrates to `flux`); n = 1 is a Lambertian downlight.
inline Luminaire cosine_power_luminaire(const std::string& name, double n, double flux_max, double watts) {
    Luminaire l;
    l.name = name;
    l.photometry_path = name + ".ies";
    Photometry& p = l.photometry;
    p.source = l.photometry_path;
    p.flux = flux_max;
    p.lamp_flux = flux_max;
    for (int g = 0; g <= 72; ++g) p.gamma.push_back(2.5 * g);
    p.c_planes = {0.0, 360.0};
    for (size_t c = 0; c < 2; ++c)
        for (double g : p.gamma)
            p.candela.push_back(g < 90 ? flux_max * (n + 1) / (2 * kLumPi) * std::pow(std::cos(g * kLumPi / 180), n) : 0.0);
    l.flux_max = flux_max;
    l.watts = watts;
    Selector ceiling;
    ceiling.materials = {"ceiling"};
    ceiling.facing = "down";
    l.mount = ceiling;
    l.mount_offset = 0.02f;
    return l;
}

}  // namespace ilp_test
