// A synthetic scene for the solver's tests, with no mesh and no plugin: two rooms side by side
// (x in [-4, 0] and [0, 4], z in [0, 6], ceiling at y = 3), separated by a wall at x = 0 with a
// door for z in [2, 3]. Sensors on the floor facing up; isotropic point lights with exact
// visibility through the wall: E = Phi / (4 pi) * cos / d^2.
#pragma once
#include <cmath>
#include <vector>

#include "ilp/candidates.hpp"
#include "ilp/contribution.hpp"
#include "ilp/estimator.hpp"
#include "ilp/sensor.hpp"

namespace ilp::test {

class TwoRoomEstimator : public RadianceEstimator {
public:
    TwoRoomEstimator() { info_.name = "two-room"; }
    const EstimatorInfo& info() const override { return info_; }
    void set_scene(const Scene&) override {}
    void set_sensors(const std::vector<SensorPoint>& s) override { sensors_ = s; }
    size_t sensor_count() const override { return sensors_.size(); }
    void estimate(const Vec3* lights, size_t light_count, size_t sensor_begin, size_t sensor_end,
                  float* irradiance, float* std_error) override {
        const size_t n = sensor_end - sensor_begin;
        for (size_t l = 0; l < light_count; ++l)
            for (size_t s = 0; s < n; ++s) {
                float e = unit_irradiance(lights[l], sensors_[sensor_begin + s]);
                for (int c = 0; c < 3; ++c) {
                    irradiance[(l * n + s) * 3 + c] = e;
                    if (std_error) std_error[(l * n + s) * 3 + c] = 0;
                }
            }
        ++calls;
    }
    static bool visible(Vec3 a, Vec3 b) {
        if ((a.x < 0) == (b.x < 0)) return true;
        float t = a.x / (a.x - b.x);
        Vec3 p = a + (b - a) * t;
        return p.z >= 2.0f && p.z <= 3.0f;
    }
    static float unit_irradiance(Vec3 light, const SensorPoint& s) {
        Vec3 d = light - s.position;
        float d2 = dot(d, d);
        float cosine = dot(d, s.normal) / std::sqrt(d2);
        if (cosine <= 0 || !visible(light, s.position)) return 0.0f;
        return float(cosine / (4 * M_PI * d2));
    }
    size_t calls = 0;

private:
    EstimatorInfo info_;
    std::vector<SensorPoint> sensors_;
};

inline SensorSet floor_sensors(int nx, int nz) {
    SensorSet out;
    for (int a = 0; a < nx; ++a)
        for (int b = 0; b < nz; ++b) {
            Sensor s;
            s.position = Vec3(-4 + 8 * (a + 0.5f) / nx, 0.001f, 6 * (b + 0.5f) / nz);
            s.normal = Vec3(0, 1, 0);
            s.region = s.position.x < 0 ? 0 : 1;
            out.push_back(s);
        }
    return out;
}

inline std::vector<SensorPoint> points_of(const SensorSet& sensors) {
    std::vector<SensorPoint> p;
    for (auto& s : sensors) p.push_back({s.position, s.normal});
    return p;
}

// Candidates on a regular grid of spacing `cell` in y in [1, 2.9], off the wall.
inline std::vector<Vec3> grid_candidates(float cell) {
    std::vector<Vec3> out;
    for (float x = -4 + cell / 2; x < 4; x += cell)
        for (float y = 1.0f + cell / 2; y < 2.95f; y += cell)
            for (float z = cell / 2; z < 6; z += cell)
                if (std::fabs(x) > 0.05f) out.emplace_back(x, y, z);
    return out;
}

inline Bounds room_bounds() {
    Bounds b;
    b.extend(Vec3(-4, 1, 0));
    b.extend(Vec3(4, 2.95f, 6));
    return b;
}

inline ContributionMatrix contributions_of(TwoRoomEstimator& est, const std::vector<Vec3>& cand,
                                           const SensorSet& sensors) {
    est.set_sensors(points_of(sensors));
    ContributionMatrix m(cand.size(), sensors.size());
    for (size_t j = 0; j < cand.size(); ++j)
        est.estimate(&cand[j], 1, 0, sensors.size(), m.column(j), nullptr);
    return m;
}

// Targets from known lights.
inline void apply_lights(TwoRoomEstimator& est, SensorSet& sensors, const std::vector<Vec3>& pos,
                         const std::vector<Rgb>& flux) {
    est.set_sensors(points_of(sensors));
    for (auto& s : sensors) s.target = Rgb(0.0f);
    std::vector<float> e(3 * sensors.size());
    for (size_t l = 0; l < pos.size(); ++l) {
        est.estimate(&pos[l], 1, 0, sensors.size(), e.data(), nullptr);
        for (size_t i = 0; i < sensors.size(); ++i)
            for (int c = 0; c < 3; ++c) sensors[i].target[c] += flux[l][c] * e[3 * i + c];
    }
}

// The two rooms' four known lights (positions, RGB fluxes) and the problem they make: the
// 20 x 15 floor sensors' targets from those lights, the 0.4 m candidate grid and its matrix.
inline const std::vector<Vec3>& four_light_positions() {
    static const std::vector<Vec3> p = {{-2.1f, 2.63f, 1.7f}, {-1.3f, 2.71f, 4.4f}, {1.9f, 2.55f, 2.2f}, {2.6f, 2.6f, 4.9f}};
    return p;
}
inline const std::vector<Rgb>& four_light_fluxes() {
    static const std::vector<Rgb> f = {Rgb(40, 40, 40), Rgb(30, 30, 30), Rgb(50, 20, 20), Rgb(35, 35, 35)};
    return f;
}
struct FourLightRooms {
    TwoRoomEstimator est;
    SensorSet sensors = floor_sensors(20, 15);
    std::vector<Vec3> cand = grid_candidates(0.4f);
    CandidateSet set;
    ContributionMatrix m;
    FourLightRooms() {
        apply_lights(est, sensors, four_light_positions(), four_light_fluxes());
        set = CandidateSet::from_positions(cand, room_bounds());
        m = contributions_of(est, cand, sensors);
    }
};

// Two lights, one per room, one of them reddish, on a 0.3 m candidate grid: the complement
// search's test problem.
struct TwoLightRooms {
    TwoRoomEstimator est;
    SensorSet sensors = floor_sensors(20, 15);
    std::vector<Vec3> cand = grid_candidates(0.3f);
    ContributionMatrix m;
    TwoLightRooms() {
        apply_lights(est, sensors, {{-2.1f, 2.63f, 1.7f}, {1.9f, 2.55f, 2.2f}}, {Rgb(40, 40, 40), Rgb(50, 20, 20)});
        m = contributions_of(est, cand, sensors);
    }
};

}  // namespace ilp::test
