// Luminaire conformance (luminaire_conformance.hpp): closed forms for a light with an emission
// profile, E = Φ·I(γ, C)·cosθ/d² (Φ = 1, I per unit flux), on the conformance scene's open
// ground, away from its occluders.
#include "estimator/luminaire_conformance.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "ilp/column_source.hpp"
#include "ilp/emission.hpp"
#include "ilp/error.hpp"
#include "ilp/math.hpp"
#include "core/number_text.hpp"

namespace ilp::estimator {
namespace {

constexpr double kLumConfPi = 3.14159265358979323846;

std::string lum_sci(double v) {
    return ::ilp::core::printf_number("%.2e", v);
}

// A profile from a function of (gamma, C) in degrees, per unit flux, sampled every `step`
// degrees in gamma and `c_step` in C (c_step >= 360: one plane).
template <class F>
EmissionProfile lum_tabulate(F f, float step, float c_step) {
    EmissionProfile p;
    for (float g = 0; g < 180; g += step) p.gamma.push_back(g);
    p.gamma.push_back(180);
    for (float c = 0; c < 360; c += c_step) p.c_planes.push_back(c);
    p.c_planes.push_back(360);
    for (float c : p.c_planes)
        for (float g : p.gamma) p.intensity.push_back(float(f(g, c >= 360 ? 0.0f : c)));
    return p;
}

double lum_rad(double deg) { return deg * kLumConfPi / 180; }

// Ground sensors facing up over x in [-2, 2], z in [-6, -2] (y up), clear of the occluders.
std::vector<SensorPoint> ground_sensors() {
    std::vector<SensorPoint> s;
    for (int i = 0; i < 9; ++i)
        for (int j = 0; j < 9; ++j) s.push_back({{-2.0f + 0.5f * i, 1e-3f, -6.0f + 0.5f * j}, {0, 1, 0}});
    return s;
}

std::vector<float> estimate_one(const ColumnSource& e, Vec3 light, const LightEmission& em) {
    std::vector<float> out(e.sensor_count() * 3);
    e.emission_columns(&light, &em, 1, 0, e.sensor_count(), out.data());
    return out;
}

Vec3 lum_rotated(Vec3 v, const double m[3][3]) {
    return {float(m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z), float(m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z),
            float(m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z)};
}

class LuminaireChecks {
public:
    LuminaireChecks(RadianceEstimator& e, const Scene& scene, double tol, std::vector<ConformanceCheck>& out)
        : e_(e), scene_(scene), tol_(tol), out_(out), sensors_(ground_sensors()), source_(e, sensors_) {}

    void run() {
        const EmissionProfile lambert =
            lum_tabulate([](float g, float) { return g <= 90 ? std::cos(lum_rad(g)) / kLumConfPi : 0.0; }, 1.0f, 360.0f);
        // A 30 degree spot: flat to 15 degrees, 0 from 16 (per unit flux: I0 = 1 / the integral).
        EmissionProfile spot =
            lum_tabulate([](float g, float) { return g <= 15 ? 1.0 : (g < 16 ? 16.0 - g : 0.0); }, 1.0f, 360.0f);
        const double spot_flux = spot.integrated();
        for (float& v : spot.intensity) v = float(v / spot_flux);
        const EmissionProfile iso = lum_tabulate([](float, float) { return 1 / (4 * kLumConfPi); }, 10.0f, 360.0f);
        // No symmetry at all, so that a wrong C = 0 or C = 90 direction shows.
        const EmissionProfile skew = lum_tabulate(
            [](float g, float c) {
                const double lobe = g < 120 ? std::pow(std::cos(lum_rad(g - 30) * 0.75), 2) : 0.0;
                return lobe * (1 + 0.6 * std::cos(lum_rad(c)) + 0.3 * std::sin(lum_rad(c))) / kLumConfPi;
            },
            2.5f, 15.0f);
        if (!guard("luminaire: profiles", [&] {
                e_.set_scene(scene_);
                source_ = ColumnSource(e_, sensors_).with_profiles({lambert, spot, iso, skew});
                source_.bind();
            }))
            return;
        check_lambertian();
        check_spot(spot);
        check_isotropic();
        check_asymmetric(skew);
        check_rotation();
    }

private:
    template <class F>
    bool guard(const std::string& name, F&& f) {
        try {
            f();
            return true;
        } catch (const std::exception& ex) {
            out_.push_back({name, false, std::string("threw: ") + ex.what()});
        } catch (...) {
            out_.push_back({name, false, "threw a non-standard exception"});
        }
        return false;
    }

    void check_lambertian() {
        double worst = 0;
        size_t n = 0;
        const bool ok = guard("luminaire: Lambertian downlight", [&] {
            // Aimed straight down, and tilted 30 degrees towards +x (gamma then differs from theta).
            const Vec3 light{0.2f, 2.5f, -4.1f};
            const Vec3 aims[] = {{0, -1, 0}, {float(std::sin(lum_rad(30))), -float(std::cos(lum_rad(30))), 0}};
            for (const Vec3& aim : aims) {
                const LightEmission em = aimed_emission(0, aim);
                const auto got = estimate_one(source_, light, em);
                for (size_t s = 0; s < sensors_.size(); ++s) {
                    const Vec3 w = light - sensors_[s].position;
                    const double d = std::sqrt(double(dot(w, w)));
                    const double cos_theta = dot(sensors_[s].normal, w) / d;
                    const double cos_gamma = -dot(w, em.nadir) / d;
                    if (cos_gamma < 0.05) continue;  // at the profile's horizon: nothing to compare
                    const double want = (cos_gamma / kLumConfPi) * cos_theta / (d * d);
                    for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(got[3 * s + c] - want) / want);
                    ++n;
                }
            }
        });
        if (!ok) return;
        out_.push_back({"luminaire: Lambertian downlight", n > 50 && worst <= tol_,
                        std::to_string(n) + " values vs I0·cosγ·cosθ/d² (aimed down and tilted 30°): max relative error " +
                            lum_sci(worst) + " (tolerance " + lum_sci(tol_) + ")"});
    }

    void check_spot(const EmissionProfile& spot) {
        double worst_in = 0, worst_out = 0, peak = 0;
        size_t in = 0, out = 0;
        const bool ok = guard("luminaire: spot cut-off", [&] {
            const Vec3 light{0, 2.0f, -4};
            const LightEmission em = aimed_emission(1, {0, -1, 0});
            // A dense patch under the spot (the cone meets the ground within 0.54 m of its axis).
            std::vector<SensorPoint> patch;
            for (int i = -12; i <= 12; ++i)
                for (int j = -12; j <= 12; ++j) patch.push_back({{0.07f * i, 1e-3f, -4 + 0.07f * j}, {0, 1, 0}});
            const auto got = estimate_one(source_.at_sensors(patch), light, em);
            const double i0 = spot.at(0, 0);
            for (size_t s = 0; s < patch.size(); ++s) {
                const Vec3 w = light - patch[s].position;
                const double d = std::sqrt(double(dot(w, w)));
                const double cos_t = w.y / d;
                const double gamma = std::acos(std::min(1.0, cos_t)) * 180 / kLumConfPi;
                const double want = i0 * cos_t / (d * d);
                peak = std::max(peak, want);
                for (int c = 0; c < 3; ++c) {
                    if (gamma > 16.5) {
                        worst_out = std::max(worst_out, double(got[3 * s + c]));
                        ++out;
                    } else if (gamma < 14.5) {
                        worst_in = std::max(worst_in, std::fabs(got[3 * s + c] - want) / want);
                        ++in;
                    }
                }
            }
        });
        if (!ok) return;
        out_.push_back({"luminaire: spot cut-off", in > 0 && out > 0 && worst_in <= tol_ && worst_out <= 1e-6 * peak,
                        std::to_string(in) + " values inside the 30° cone: max relative error " + lum_sci(worst_in) + "; " +
                            std::to_string(out) + " outside: max " + lum_sci(peak > 0 ? worst_out / peak : worst_out) +
                            " of the peak (must be 0)"});
    }

    void check_isotropic() {
        double worst = 0;
        const bool ok = guard("luminaire: isotropic profile", [&] {
            const Vec3 light{-0.7f, 1.8f, -3.3f};
            const auto with = estimate_one(source_, light, aimed_emission(2, {0.3f, -1, 0.2f}));
            const auto none = estimate_one(source_, light, LightEmission{});
            std::vector<float> plain(sensors_.size() * 3);
            source_.columns(&light, 1, plain.data());
            for (size_t k = 0; k < plain.size(); ++k) {
                if (!(plain[k] > 0)) continue;
                worst = std::max(worst, std::fabs(double(with[k]) - plain[k]) / plain[k]);
                worst = std::max(worst, std::fabs(double(none[k]) - plain[k]) / plain[k]);
            }
        });
        if (!ok) return;
        out_.push_back({"luminaire: isotropic profile", worst <= 1e-5,
                        "a constant 1/(4π) profile and an isotropic record vs estimate(): max relative difference " +
                            lum_sci(worst) + " (tolerance 1e-5)"});
    }

    // The C-gamma conventions of emission.hpp (C = 0 along c0, C = 90 along cross(c0, nadir)):
    // an asymmetric profile against the host's own lookup, EmissionProfile::toward.
    void check_asymmetric(const EmissionProfile& skew) {
        double worst = 0;
        size_t n = 0;
        const bool ok = guard("luminaire: C-gamma frame", [&] {
            const Vec3 light{-0.4f, 2.1f, -3.9f};
            const LightEmission em = aimed_emission(3, {0.2f, -1, -0.3f});
            const auto got = estimate_one(source_, light, em);
            double peak = 0;
            std::vector<double> want(sensors_.size());
            for (size_t s = 0; s < sensors_.size(); ++s) {
                const Vec3 w = light - sensors_[s].position;
                const double d = std::sqrt(double(dot(w, w)));
                const Vec3 leaving = w * float(-1 / d);
                want[s] = double(skew.toward(leaving, em.nadir, em.c0)) * (dot(sensors_[s].normal, w) / d) / (d * d);
                peak = std::max(peak, want[s]);
            }
            for (size_t s = 0; s < sensors_.size(); ++s) {
                if (want[s] < 0.05 * peak) continue;  // near the lobe's edge the angles' rounding dominates
                for (int c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(got[3 * s + c] - want[s]) / want[s]);
                ++n;
            }
        });
        if (!ok) return;
        out_.push_back({"luminaire: C-gamma frame", n > 20 && worst <= tol_,
                        std::to_string(n) + " values of a profile without symmetry, tilted, vs the C-gamma convention "
                                            "(C = 0 along c0, C = 90 along c0 × nadir): max relative error " +
                            lum_sci(worst) + " (tolerance " + lum_sci(tol_) + ")"});
    }

    void check_rotation() {
        double worst = 0, change = 0;
        const bool ok = guard("luminaire: rotation invariance", [&] {
            const Vec3 light{0.3f, 2.2f, -4.2f};
            const LightEmission em = aimed_emission(3, {0.4f, -1, 0.15f});
            e_.set_scene(scene_);
            source_.rebind();
            const auto base = estimate_one(source_, light, em);
            LightEmission spun = em;  // the same aim turned 90 degrees about itself
            spun.c0 = normalize(cross(em.nadir, em.c0));
            const auto turned_c0 = estimate_one(source_, light, spun);
            // A rotation by 70 degrees about (1, 2, 2) / 3.
            const double a = lum_rad(70), ux = 1.0 / 3, uy = 2.0 / 3, uz = 2.0 / 3;
            const double c = std::cos(a), s = std::sin(a), t = 1 - c;
            const double m[3][3] = {{t * ux * ux + c, t * ux * uy - s * uz, t * ux * uz + s * uy},
                                    {t * ux * uy + s * uz, t * uy * uy + c, t * uy * uz - s * ux},
                                    {t * ux * uz - s * uy, t * uy * uz + s * ux, t * uz * uz + c}};
            std::vector<Vec3> positions;
            for (Vec3 p : scene_.positions()) positions.push_back(lum_rotated(p, m));
            e_.set_scene(Scene::from_triangles(positions, scene_.triangles(), scene_.materials(), scene_.groups(), {},
                                               UpAxis::Y, "<conformance scene, rotated>"));
            std::vector<SensorPoint> sensors;
            for (const SensorPoint& x : sensors_) sensors.push_back({lum_rotated(x.position, m), lum_rotated(x.normal, m)});
            const ColumnSource rotated = source_.at_sensors(sensors);
            LightEmission em2 = em;
            em2.nadir = lum_rotated(em.nadir, m);
            em2.c0 = lum_rotated(em.c0, m);
            const auto moved = estimate_one(rotated, lum_rotated(light, m), em2);
            double peak = 0;
            for (float v : base) peak = std::max(peak, double(v));
            if (!(peak > 0)) throw Error("the light lit no sensor");
            for (size_t k = 0; k < base.size(); ++k) {
                worst = std::max(worst, std::fabs(double(base[k]) - moved[k]) / peak);
                change = std::max(change, std::fabs(double(base[k]) - turned_c0[k]) / peak);
            }
            e_.set_scene(scene_);
            source_.rebind();
        });
        if (!ok) return;
        // The profile has no symmetry: turning only c0 must change the result (else C is ignored).
        out_.push_back({"luminaire: rotation invariance", worst <= 1e-4 && change > 0.05,
                        "scene, sensors, light and aim rotated 70° together: max difference " + lum_sci(worst) +
                            " of the peak (tolerance 1e-4); turning only the aim's C = 0 direction changes it by " +
                            lum_sci(change) + " (must exceed 5e-02)"});
    }

    RadianceEstimator& e_;
    const Scene& scene_;
    double tol_;
    std::vector<ConformanceCheck>& out_;
    std::vector<SensorPoint> sensors_;
    ColumnSource source_;  // sensors_ with the four test profiles
};

}  // namespace

void check_luminaires(RadianceEstimator& estimator, const Scene& scene, double tolerance,
                      std::vector<ConformanceCheck>& checks) {
    LuminaireChecks(estimator, scene, tolerance, checks).run();
}

}  // namespace ilp::estimator
