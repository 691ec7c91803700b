// Emission profiles (luminaires) in pathtrace and opencl, against direct and against linearity:
// opencl must equal direct to float precision; pathtrace with bounces=0 must equal direct, and
// with bounces its indirect light must scale with the profile (the gather paths do not depend
// on the lights, so the estimate is linear in the profile table, entry by entry).
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "ilp/emission.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/photometry.hpp"
#include "ilp/plugin_abi.h"
#include "ilp/scene.hpp"

namespace {

constexpr double kEmissionTestPi = 3.14159265358979323846;

const ilp::PluginRegistry& lum_registry() {
    static ilp::PluginRegistry reg({ILP_PLUGIN_DIR}, false, false);
    return reg;
}

std::unique_ptr<ilp::RadianceEstimator> lum_make(const std::string& name, const ilp::EstimatorOptions& o = {}) {
    for (const auto& r : lum_registry().records())
        if (r.usable && r.info.name == name) {
            try {
                return lum_registry().create(name, o);
            } catch (const ilp::Error& e) {
                const std::string what = e.what();
                if (what.find("no OpenCL platform") != std::string::npos || what.find("none has a device") != std::string::npos) {
                    MESSAGE("no OpenCL device: skipped (" << what << ")");
                    return nullptr;
                }
                throw;
            }
        }
    MESSAGE("estimator " << name << " not built: skipped");
    return nullptr;
}

// A closed box room 6 x 4 x 3 (z up, normals inward are not needed: both sides reflect), with a
// pillar, albedo 0.6.
ilp::Scene lum_room() {
    std::vector<ilp::Vec3> p;
    std::vector<ilp::Triangle> t;
    auto box = [&](ilp::Vec3 lo, ilp::Vec3 hi) {
        const uint32_t b = uint32_t(p.size());
        for (int i = 0; i < 8; ++i) p.push_back({i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z});
        const uint32_t f[12][3] = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                                   {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
        for (const auto& q : f) t.push_back({{b + q[0], b + q[1], b + q[2]}, 0, 0});
    };
    box({-3, -2, 0}, {3, 2, 3});
    box({0.8f, -0.3f, 0}, {1.2f, 0.1f, 2.0f});
    std::vector<ilp::Material> m(1);
    m[0].name = "grey";
    m[0].albedo = {0.6f, 0.6f, 0.6f};
    return ilp::Scene::from_triangles(p, t, m, {}, {}, ilp::UpAxis::Z);
}

std::vector<ilp::SensorPoint> lum_sensors() {
    std::vector<ilp::SensorPoint> s;
    for (int i = 0; i < 24; ++i)
        for (int j = 0; j < 16; ++j) s.push_back({{-2.9f + 5.8f * (i + 0.5f) / 24, -1.9f + 3.8f * (j + 0.5f) / 16, 1e-3f}, {0, 0, 1}});
    for (int i = 0; i < 12; ++i)  // a wall, facing +x
        for (int j = 0; j < 6; ++j) s.push_back({{-2.999f, -1.9f + 3.8f * (i + 0.5f) / 12, 0.1f + 2.8f * (j + 0.5f) / 6}, {1, 0, 0}});
    return s;
}

ilp::EmissionProfile lum_profile(const char* file) {
    return ilp::load_photometry(std::string(ILP_SOURCE_DIR) + "/tests/data/photometry/" + file).profile();
}

struct LumCase {
    std::vector<ilp::Vec3> lights;
    std::vector<ilp::LightEmission> emission;
};

LumCase lum_case() {
    LumCase c;
    c.lights = {{0.1f, 0.2f, 2.7f}, {-1.5f, 1.0f, 2.6f}, {2.0f, -1.0f, 2.5f}, {-2.0f, -1.2f, 1.5f}, {0.5f, 1.5f, 2.0f}};
    c.emission = {ilp::aimed_emission(0, {0, 0, -1}), ilp::aimed_emission(1, {0.3f, -0.2f, -1}),
                  ilp::aimed_emission(2, {-0.5f, 0.4f, -1}), ilp::aimed_emission(2, {-1, 0.2f, -0.3f}), ilp::LightEmission{}};
    return c;
}

std::vector<float> lum_run(ilp::RadianceEstimator& est, const LumCase& c, size_t ns) {
    std::vector<float> out(c.lights.size() * ns * 3);
    est.estimate_emission(c.lights.data(), c.emission.data(), c.lights.size(), 0, ns, out.data(), nullptr);
    return out;
}

}  // namespace

TEST_CASE("emission estimators: opencl equals direct with profiles to 1e-5 relative") {
    auto cl = lum_make("opencl");
    auto direct = lum_make("direct");
    if (!cl || !direct) return;
    CHECK((cl->info().capabilities & ILP_CAP_EMISSION_PROFILES) != 0);
    const ilp::Scene scene = lum_room();
    const auto sensors = lum_sensors();
    const std::vector<ilp::EmissionProfile> profiles = {lum_profile("lambertian.ies"), lum_profile("spot30.ldt"),
                                                        lum_profile("wallwasher.ies")};
    for (auto* e : {cl.get(), direct.get()}) {
        e->set_scene(scene);
        e->set_sensors(sensors);
        e->set_profiles(profiles);
    }
    const LumCase c = lum_case();
    const auto a = lum_run(*cl, c, sensors.size());
    const auto b = lum_run(*direct, c, sensors.size());
    // The packet and the single-ray kernels look profiles up alike: the same bytes.
    for (const char* traversal : {"packet", "ray"}) {
        CAPTURE(traversal);
        auto forced = lum_make("opencl", {{"traversal", traversal}});
        REQUIRE(forced);
        forced->set_scene(scene);
        forced->set_sensors(sensors);
        forced->set_profiles(profiles);
        const auto f = lum_run(*forced, c, sensors.size());
        CHECK(f.size() == a.size());
        CHECK(std::memcmp(f.data(), a.data(), std::min(f.size(), a.size()) * sizeof(float)) == 0);
    }
    // Entry by entry, relative to the entry (everywhere, and where it is at least 5 % of its
    // light's peak) and relative to the light's peak. The kernel runs the SDK's lookup step for
    // step (the same derived tables); where a profile falls steeply to zero (a lobe's edge),
    // float rounding that differs between the two (FMA contraction, the C planes' atan2) is the
    // largest share of a small value.
    const size_t per_light = sensors.size() * 3;
    double worst = 0, worst_of_peak = 0, worst_any = 0;
    size_t lit = 0, visibility = 0;
    for (size_t l = 0; l < c.lights.size(); ++l) {
        double peak = 0;
        for (size_t k = l * per_light; k < (l + 1) * per_light; ++k) peak = std::max(peak, double(b[k]));
        for (size_t k = l * per_light; k < (l + 1) * per_light; ++k) {
            if ((a[k] > 0) != (b[k] > 0)) {
                ++visibility;  // a shadow ray grazing an edge: the two traversals may decide differently
                continue;
            }
            if (!(b[k] > 0)) continue;
            ++lit;
            const double diff = std::fabs(double(a[k]) - b[k]);
            worst_any = std::max(worst_any, diff / b[k]);
            worst_of_peak = std::max(worst_of_peak, diff / peak);
            if (b[k] >= 0.05 * peak) worst = std::max(worst, diff / b[k]);
        }
    }
    MESSAGE("opencl vs direct with profiles: max relative difference " << worst << " (entries >= 5 % of their light's peak), "
            << worst_of_peak << " of the peak (all entries), " << worst_any << " entry-relative (all), over " << lit
            << " lit entries, " << visibility << " visibility flips");
    CHECK(worst < 1e-5);
    CHECK(worst_any < 1e-5);
    CHECK(worst_of_peak < 1e-5);
    CHECK(lit > a.size() / 4);
    CHECK(visibility <= a.size() / 1000);
    // Without emission records the kernel is the isotropic one, bit for bit as before.
    std::vector<float> plain_cl(c.lights.size() * sensors.size() * 3), plain_direct(plain_cl.size());
    cl->estimate(c.lights.data(), c.lights.size(), 0, sensors.size(), plain_cl.data(), nullptr);
    direct->estimate(c.lights.data(), c.lights.size(), 0, sensors.size(), plain_direct.data(), nullptr);
    const size_t last = (c.lights.size() - 1) * sensors.size() * 3;  // the isotropic light of the case
    for (size_t k = last; k < a.size(); ++k) CHECK(a[k] == plain_cl[k]);
}

TEST_CASE("emission estimators: pathtrace with bounces=0 equals direct, with profiles") {
    auto pt = lum_make("pathtrace", {{"bounces", "0"}, {"samples", "1"}});
    auto direct = lum_make("direct");
    if (!pt || !direct) return;
    CHECK((pt->info().capabilities & ILP_CAP_EMISSION_PROFILES) != 0);
    const ilp::Scene scene = lum_room();
    const auto sensors = lum_sensors();
    const std::vector<ilp::EmissionProfile> profiles = {lum_profile("lambertian.ies"), lum_profile("spot30.ldt"),
                                                        lum_profile("wallwasher.ies")};
    for (auto* e : {pt.get(), direct.get()}) {
        e->set_scene(scene);
        e->set_sensors(sensors);
        e->set_profiles(profiles);
    }
    const LumCase c = lum_case();
    const auto a = lum_run(*pt, c, sensors.size());
    const auto b = lum_run(*direct, c, sensors.size());
    double worst = 0;
    size_t flips = 0;
    for (size_t k = 0; k < a.size(); ++k) {
        if ((a[k] > 0) != (b[k] > 0)) {
            ++flips;
            continue;
        }
        if (b[k] > 0) worst = std::max(worst, std::fabs(double(a[k]) - b[k]) / b[k]);
    }
    CHECK(worst < 1e-5);
    CHECK(flips <= a.size() / 1000);
}

TEST_CASE("emission estimators: pathtrace's indirect light is linear in the profile table") {
    auto pt = lum_make("pathtrace", {{"bounces", "2"}, {"samples", "16"}, {"seed", "7"}});
    if (!pt) return;
    // Down: I = cos(gamma) / (2 pi) below the horizon; up: the same above; both = |cos| / (2 pi).
    ilp::EmissionProfile down, up, both;
    for (int g = 0; g <= 180; g += 2) down.gamma.push_back(float(g));
    down.c_planes = {0, 360};
    for (int c = 0; c < 2; ++c)
        for (float g : down.gamma) {
            const float v = float(std::cos(g * kEmissionTestPi / 180) / (2 * kEmissionTestPi));
            down.intensity.push_back(std::max(v, 0.0f));
            up.intensity.push_back(std::max(-v, 0.0f));
            both.intensity.push_back(std::fabs(v));
        }
    up.gamma = both.gamma = down.gamma;
    up.c_planes = both.c_planes = down.c_planes;
    const ilp::Scene scene = lum_room();
    const auto sensors = lum_sensors();
    pt->set_scene(scene);
    pt->set_sensors(sensors);
    pt->set_profiles({down, up, both});
    const ilp::Vec3 light{-0.5f, 0.5f, 2.0f};
    std::vector<std::vector<float>> out(3, std::vector<float>(sensors.size() * 3));
    for (uint32_t p = 0; p < 3; ++p) {
        const ilp::LightEmission e = ilp::aimed_emission(p, {0, 0, -1});
        pt->estimate_emission(&light, &e, 1, 0, sensors.size(), out[p].data(), nullptr);
    }
    double worst = 0, peak = 0;
    for (size_t k = 0; k < out[2].size(); ++k) peak = std::max(peak, double(out[2][k]));
    for (size_t k = 0; k < out[2].size(); ++k)
        worst = std::max(worst, std::fabs(double(out[0][k]) + out[1][k] - out[2][k]) / peak);
    CHECK(worst < 1e-5);
    // The uplight reaches the floor only by bounces: some light, and all of it indirect.
    double up_floor = 0;
    for (size_t s = 0; s < 24 * 16; ++s) up_floor += out[1][3 * s];
    CHECK(up_floor > 0);
    auto flat = lum_make("pathtrace", {{"bounces", "0"}, {"samples", "1"}});
    flat->set_scene(scene);
    flat->set_sensors(sensors);
    flat->set_profiles({down, up, both});
    std::vector<float> direct_only(sensors.size() * 3);
    const ilp::LightEmission e = ilp::aimed_emission(1, {0, 0, -1});
    flat->estimate_emission(&light, &e, 1, 0, sensors.size(), direct_only.data(), nullptr);
    for (size_t s = 0; s < 24 * 16; ++s) CHECK(direct_only[3 * s] == 0.0f);
}
