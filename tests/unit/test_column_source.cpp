// The column source (ilp/column_source.hpp): the estimator bound to one sensor set, re-bound only
// when another source of the same estimator ran in between; columns equal to the closed form;
// profiles and a fixed emission; a source made for other sensors refused by name.
#include <cmath>
#include <string>
#include <vector>

#include <doctest/doctest.h>
#include "ilp/column_source.hpp"
#include "ilp/error.hpp"

namespace {

constexpr double kCsPi = 3.14159265358979323846;

// Free space, closed form E = cos / (4π d²) for isotropic lights; a profiled light scales it by
// 2 × (profile index + 1), so the test can tell which profile list the estimator holds.
class CountingEstimator : public ilp::RadianceEstimator {
public:
    const ilp::EstimatorInfo& info() const override { return info_; }
    void set_scene(const ilp::Scene&) override {}
    void set_sensors(const std::vector<ilp::SensorPoint>& s) override {
        sensors_ = s;
        ++sensor_binds;
    }
    size_t sensor_count() const override { return sensors_.size(); }
    void estimate(const ilp::Vec3* lights, size_t n, size_t b, size_t e, float* out, float*) override {
        for (size_t l = 0; l < n; ++l)
            for (size_t s = b; s < e; ++s)
                for (int c = 0; c < 3; ++c) out[(l * (e - b) + (s - b)) * 3 + size_t(c)] = float(closed_form(lights[l], s));
    }
    void set_profiles(const std::vector<ilp::EmissionProfile>& p) override {
        profiles_ = p.size();
        ++profile_binds;
    }
    void estimate_emission(const ilp::Vec3* lights, const ilp::LightEmission* em, size_t n, size_t b, size_t e,
                           float* out, float*) override {
        for (size_t l = 0; l < n; ++l) {
            if (em[l].profile != ilp::LightEmission::kIsotropic && em[l].profile >= profiles_)
                throw ilp::Error("profile " + std::to_string(em[l].profile) + " not given");
            const double k = em[l].profile == ilp::LightEmission::kIsotropic ? 1.0 : 2.0 * (em[l].profile + 1);
            for (size_t s = b; s < e; ++s)
                for (int c = 0; c < 3; ++c)
                    out[(l * (e - b) + (s - b)) * 3 + size_t(c)] = float(k * closed_form(lights[l], s));
        }
    }
    double closed_form(ilp::Vec3 light, size_t s) const {
        const ilp::SensorPoint& p = sensors_[s];
        const double wx = light.x - p.position.x, wy = light.y - p.position.y, wz = light.z - p.position.z;
        const double d2 = wx * wx + wy * wy + wz * wz;
        const double cosine = (wx * p.normal.x + wy * p.normal.y + wz * p.normal.z) / std::sqrt(d2);
        return cosine > 0 ? cosine / (4 * kCsPi * d2) : 0.0;
    }
    int sensor_binds = 0, profile_binds = 0;

private:
    ilp::EstimatorInfo info_{"counting", "1", "test", 1, 0, "", ""};
    std::vector<ilp::SensorPoint> sensors_;
    size_t profiles_ = 0;
};

ilp::SensorSet cs_floor_sensors(int n, float z = 0) {
    ilp::SensorSet s;
    for (int i = 0; i < n; ++i) {
        ilp::Sensor x;
        x.position = {0.25f * float(i), 0.5f, z};
        x.normal = {0, 0, 1};
        s.push_back(x);
    }
    return s;
}

ilp::EmissionProfile cs_flat_profile() {
    ilp::EmissionProfile p;
    p.gamma = {0, 180};
    p.c_planes = {0, 360};
    p.intensity.assign(4, float(1 / (4 * kCsPi)));
    return p;
}

}  // namespace

TEST_CASE("column source: binds once per sensor set, columns follow the closed form") {
    CountingEstimator est;
    const ilp::SensorSet a = cs_floor_sensors(5), b = cs_floor_sensors(3, 0.5f);
    const ilp::ColumnSource sa(est, a), sb(est, b);
    CHECK(est.sensor_binds == 0);  // made, not bound yet
    const std::vector<ilp::Vec3> lights = {{0.3f, 0.5f, 2.0f}, {1.0f, 0.1f, 1.5f}};
    std::vector<float> ca = sa.columns(lights);
    REQUIRE(ca.size() == 2 * 5 * 3);
    const std::vector<float> again = sa.columns(lights);
    CHECK(est.sensor_binds == 1);  // the second call found its sensors bound
    CHECK(again == ca);
    for (size_t l = 0; l < 2; ++l)
        for (size_t s = 0; s < 5; ++s)
            CHECK(ca[(l * 5 + s) * 3] == doctest::Approx(est.closed_form(lights[l], s)).epsilon(1e-6));
    // Another source of the same estimator re-binds it, and so does the first one afterwards.
    const std::vector<float> cb = sb.columns(lights);
    CHECK(cb.size() == 2 * 3 * 3);
    CHECK(est.sensor_binds == 2);
    CHECK(sa.columns(lights) == ca);
    CHECK(est.sensor_binds == 3);
    // A copy shares the binding; a sensor sub-range is the same numbers.
    const ilp::ColumnSource copy = sa;
    std::vector<float> part(2 * 3 * 3);
    copy.columns(lights.data(), 2, 1, 4, part.data());
    CHECK(est.sensor_binds == 3);
    for (size_t l = 0; l < 2; ++l)
        for (size_t s = 1; s < 4; ++s)
            for (int c = 0; c < 3; ++c) CHECK(part[(l * 3 + (s - 1)) * 3 + size_t(c)] == ca[(l * 5 + s) * 3 + size_t(c)]);
    // rebind() after the host set the sensors itself.
    est.set_sensors({});
    CHECK(sa.columns(lights) == ca);  // the count no longer matches: bound again
    CHECK(est.sensor_binds == 5);
    sa.rebind();
    sa.bind();
    CHECK(est.sensor_binds == 6);
}

TEST_CASE("column source: profiles and a fixed emission, bound with the sensors") {
    CountingEstimator est;
    const ilp::SensorSet a = cs_floor_sensors(4);
    const ilp::ColumnSource plain(est, a);
    const ilp::ColumnSource profiled = plain.with_profiles({cs_flat_profile(), cs_flat_profile()});
    const ilp::Vec3 light{0.5f, 0.5f, 1.0f};
    std::vector<float> iso(4 * 3), second(4 * 3), emitted(4 * 3);
    plain.columns(&light, 1, iso.data());
    CHECK(est.profile_binds == 0);  // an isotropic source needs no profiles
    const ilp::LightEmission em = ilp::aimed_emission(1, {0, 0, -1});
    profiled.emission_columns(&light, &em, 1, 0, 4, second.data());
    CHECK(est.profile_binds == 1);
    CHECK(est.sensor_binds == 1);  // same sensor set: only the profiles were given
    profiled.with_emission(em).columns(&light, 1, emitted.data());
    CHECK(est.profile_binds == 1);
    for (size_t k = 0; k < iso.size(); ++k) {
        CHECK(second[k] == doctest::Approx(4.0 * iso[k]).epsilon(1e-6));  // profile 1: factor 4
        CHECK(emitted[k] == second[k]);
    }
    CHECK_THROWS_AS(plain.with_emission(em), ilp::Error);  // names a profile the source lacks
}

TEST_CASE("column source: a source made for other sensors is refused by name") {
    CountingEstimator est;
    const ilp::SensorSet a = cs_floor_sensors(4);
    ilp::SensorSet moved = a;
    moved[2].position.x += 1e-3f;
    const ilp::ColumnSource sa(est, a);
    CHECK_NOTHROW(sa.require_sensors(a, "solve"));
    try {
        sa.require_sensors(moved, "design_error");
        FAIL("no error");
    } catch (const ilp::Error& e) {
        CHECK(std::string(e.what()).find("design_error: the column source holds another sensor set") != std::string::npos);
    }
    CHECK_THROWS_AS(sa.require_sensors(cs_floor_sensors(3), "solve"), ilp::Error);
    std::vector<float> out(3);
    const ilp::Vec3 light{0, 0, 1};
    CHECK_THROWS_AS(sa.columns(&light, 1, 3, 5, out.data()), ilp::Error);  // range past the set
}
