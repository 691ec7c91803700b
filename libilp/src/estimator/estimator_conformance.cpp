// The conformance check behind `ilp check-estimator` (see ilp/conformance.hpp for the list).
//
// The scene is a black 20 m × 20 m ground quad with two 1 m occluder quads hovering 1 m above
// it, one wound facing up and one facing down: real scenes have inconsistent winding, so
// shadows that appear under only one of them are a bug, not a feature. Expected values come
// from the closed form; which pairs are occluded is decided here by exact segment/quad tests,
// and pairs whose segment passes within kMargin of a quad's edge are left out of the
// comparisons, so that a correct estimator never fails on a ray-epsilon technicality.
#include "ilp/conformance.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "estimator/luminaire_conformance.hpp"
#include "ilp/column_source.hpp"
#include "ilp/error.hpp"
#include "ilp/math.hpp"
#include "ilp/plugin_abi.h"
#include "ilp/scene.hpp"

namespace ilp {

bool ConformanceReport::passed() const {
    if (checks.empty()) return false;
    for (const auto& c : checks)
        if (!c.passed) return false;
    return true;
}

namespace {

constexpr float kPi = 3.14159265358979323846f;
constexpr float kMargin = 0.05f;        // metres from a quad edge that count as "ambiguous"
constexpr float kSensorOffset = 1e-3f;  // sensors on the ground float this far off it
const char* const kBogusOption = "ilp_conformance_no_such_option";

// An axis-aligned horizontal quad (y = height), for the occlusion ground truth.
struct Quad {
    float x0, x1, z0, z1, y;
    bool wound_up;
    const char* name;
};

const Quad kGround{-10, 10, -10, 10, 0, true, "ground"};
const Quad kOccluderUp{-3.5f, -2.5f, -0.5f, 0.5f, 1, true, "occluder wound up"};
const Quad kOccluderDown{2.5f, 3.5f, -0.5f, 0.5f, 1, false, "occluder wound down"};
const Quad kQuads[] = {kGround, kOccluderUp, kOccluderDown};

enum class Crossing { None, Inside, Ambiguous };

// Where the open segment a→b crosses the quad's plane, relative to the quad.
Crossing crossing(int qi, Vec3 a, Vec3 b) {
    const Quad& q = kQuads[qi];
    const float da = a.y - q.y, db = b.y - q.y;
    if ((da > 0) == (db > 0) || da == 0 || db == 0) {
        // Same side, or an end point lies in the plane: for the ground that is a sensor's own
        // surface (handled by the cosine); for an occluder, treat as ambiguous.
        if ((da == 0 || db == 0) && qi != 0) return Crossing::Ambiguous;
        return Crossing::None;
    }
    const float t = da / (da - db);
    const float x = a.x + t * (b.x - a.x), z = a.z + t * (b.z - a.z);
    // Signed distance to the quad boundary: positive inside.
    const float inside = std::min(std::min(x - q.x0, q.x1 - x), std::min(z - q.z0, q.z1 - z));
    if (std::fabs(inside) < kMargin) return Crossing::Ambiguous;
    // A crossing right next to an end point depends on how the estimator offsets its rays.
    const float len = length(b - a);
    if (t * len < kMargin || (1 - t) * len < kMargin) return Crossing::Ambiguous;
    return inside > 0 ? Crossing::Inside : Crossing::None;
}

Scene make_scene() {
    std::vector<Vec3> positions;
    std::vector<Triangle> triangles;
    uint32_t group = 0;
    for (const Quad& q : kQuads) {
        const uint32_t base = static_cast<uint32_t>(positions.size());
        positions.push_back({q.x0, q.y, q.z0});
        positions.push_back({q.x1, q.y, q.z0});
        positions.push_back({q.x1, q.y, q.z1});
        positions.push_back({q.x0, q.y, q.z1});
        // Counter-clockwise seen from +y faces up: (x0,z1) -> (x1,z1) -> (x1,z0) ...
        if (q.wound_up) {
            triangles.push_back({{base + 0, base + 3, base + 2}, 0, group});
            triangles.push_back({{base + 0, base + 2, base + 1}, 0, group});
        } else {
            triangles.push_back({{base + 0, base + 2, base + 3}, 0, group});
            triangles.push_back({{base + 0, base + 1, base + 2}, 0, group});
        }
        ++group;
    }
    std::vector<Material> materials{{"conformance_black", Rgb(0.0f)}};
    std::vector<std::string> groups{kGround.name, kOccluderUp.name, kOccluderDown.name};
    return Scene::from_triangles(std::move(positions), std::move(triangles), std::move(materials),
                                 std::move(groups), {}, UpAxis::Y, "<conformance scene>");
}

std::vector<Vec3> main_lights() {
    std::vector<Vec3> l;
    for (float cx : {-3.0f, 3.0f}) {  // above each occluder, off-centre a little
        l.push_back({cx, 2.5f, 0.0f});
        l.push_back({cx + 0.1f, 2.5f, -0.1f});
        l.push_back({cx - 0.1f, 3.0f, 0.05f});
    }
    l.push_back({0.0f, 1.5f, 3.0f});
    l.push_back({-5.0f, 3.0f, -4.0f});
    l.push_back({6.0f, 0.5f, 6.0f});
    l.push_back({1.0f, 4.0f, -7.0f});
    l.push_back({-3.0f, 0.5f, 0.0f});   // between an occluder and the ground
    l.push_back({0.0f, -1.0f, 0.0f});   // below the ground
    l.push_back({-2.0f, -2.5f, 3.0f});
    return l;
}

std::vector<SensorPoint> main_sensors() {
    std::vector<SensorPoint> s;
    const Vec3 up{0, 1, 0}, down{0, -1, 0};
    for (float x = -7; x <= 7; x += 2)       // lit ground, facing up
        for (float z : {-6.0f, 4.0f, 7.5f}) s.push_back({{x, kSensorOffset, z}, up});
    for (float cx : {-3.0f, 3.0f})           // in the shadow of each occluder
        for (float dx : {-0.2f, 0.0f, 0.2f})
            for (float dz : {-0.2f, 0.2f}) s.push_back({{cx + dx, kSensorOffset, dz}, up});
    for (float x : {-6.0f, -1.0f, 0.5f, 5.0f})  // under the ground, facing down
        s.push_back({{x, -kSensorOffset, 1.0f}, down});
    // Free-floating sensors with tilted normals: the cosine must use the sensor's normal.
    s.push_back({{-1.0f, 0.5f, -2.0f}, normalize(Vec3{0.5f, 0.8f, 0.0f})});
    s.push_back({{2.0f, 0.5f, 2.0f}, normalize(Vec3{-0.3f, 0.4f, 0.8f})});
    s.push_back({{0.0f, 0.5f, -5.0f}, normalize(Vec3{0.0f, -0.6f, 0.8f})});
    s.push_back({{4.0f, 1.5f, -3.0f}, normalize(Vec3{-1.0f, 0.0f, 0.0f})});
    return s;
}

// The closed form, and what the exact geometry says about the pair.
struct Pair {
    float unshadowed = 0;   // Φ·max(0, n·ω)/(4π d²) with Φ = 1
    bool facing_away = false;
    bool ambiguous = false;
    int blocker = -1;       // index into kQuads, or -1
};

Pair classify(Vec3 light, const SensorPoint& s) {
    Pair p;
    const Vec3 d = light - s.position;
    const float d2 = dot(d, d);
    const float cosine = dot(s.normal, d) / std::sqrt(d2);
    if (cosine <= 1e-4f) {
        p.facing_away = cosine <= 0;
        p.ambiguous = !p.facing_away;  // grazing: float noise decides
        return p;
    }
    p.unshadowed = cosine / (4 * kPi * d2);
    for (int q = 0; q < 3; ++q) {
        Crossing c = crossing(q, s.position, light);
        if (c == Crossing::Ambiguous) p.ambiguous = true;
        if (c == Crossing::Inside && p.blocker < 0) p.blocker = q;
    }
    return p;
}

std::string fmt(const char* format, double a) {
    char buf[64];
    std::snprintf(buf, sizeof buf, format, a);
    return buf;
}

std::string sci(double v) { return fmt("%.2e", v); }

// Runs one estimate over [0, sensors) × lights, in blocks, into a full candidate-major buffer.
std::vector<float> estimate_tiled(const ColumnSource& e, const std::vector<Vec3>& lights,
                                  size_t block_lights, size_t block_sensors,
                                  std::vector<float>* std_error = nullptr) {
    const size_t sensors = e.sensor_count();
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::vector<float> out(lights.size() * sensors * 3, nan);
    if (std_error) std_error->assign(out.size(), nan);
    std::vector<float> block, block_err;
    for (size_t l0 = 0; l0 < lights.size(); l0 += block_lights) {
        const size_t nl = std::min(block_lights, lights.size() - l0);
        for (size_t s0 = 0; s0 < sensors; s0 += block_sensors) {
            const size_t ns = std::min(block_sensors, sensors - s0);
            // NaN-filled, so that an entry the estimator forgets to write is caught.
            block.assign(nl * ns * 3, nan);
            if (std_error) block_err.assign(block.size(), nan);
            e.columns(lights.data() + l0, nl, s0, s0 + ns, block.data(), std_error ? block_err.data() : nullptr);
            for (size_t l = 0; l < nl; ++l)
                for (size_t s = 0; s < ns; ++s)
                    for (int c = 0; c < 3; ++c) {
                        const size_t src = (l * ns + s) * 3 + c;
                        const size_t dst = ((l0 + l) * sensors + s0 + s) * 3 + c;
                        out[dst] = block[src];
                        if (std_error) (*std_error)[dst] = block_err[src];
                    }
        }
    }
    return out;
}

// Index of the first entry that is not finite or negative, or npos.
size_t first_bad(const std::vector<float>& v) {
    for (size_t k = 0; k < v.size(); ++k)
        if (!std::isfinite(v[k]) || v[k] < 0) return k;
    return std::string::npos;
}

// Largest relative difference between two results of the same inputs.
double max_relative_difference(const std::vector<float>& a, const std::vector<float>& b,
                               size_t* where) {
    double worst = 0;
    float scale = 0;
    for (float x : a) scale = std::max(scale, std::fabs(x));
    const double floor = std::max(1e-30, 1e-7 * scale);
    for (size_t k = 0; k < a.size(); ++k) {
        if (a[k] == b[k]) continue;
        const double d = std::fabs(double(a[k]) - b[k]) /
                         std::max(floor, double(std::max(std::fabs(a[k]), std::fabs(b[k]))));
        if (!(d <= worst)) {  // NaN-safe: a NaN difference is the worst
            worst = std::isnan(d) ? std::numeric_limits<double>::infinity() : d;
            if (where) *where = k;
        }
    }
    return worst;
}

std::string entry_name(size_t k, size_t sensors) {
    return "light " + std::to_string(k / (3 * sensors)) + ", sensor " +
           std::to_string((k / 3) % sensors) + ", channel " + std::to_string(k % 3);
}

class Checker {
public:
    Checker(const EstimatorFactory& factory, const ConformanceOptions& options)
        : factory_(factory), options_(options), scene_(make_scene()), lights_(main_lights()),
          sensors_(main_sensors()) {}

    ConformanceReport run() {
        std::unique_ptr<RadianceEstimator> a = create_checked();
        if (a) {
            report_.info = a->info();
            std::vector<float> full;
            if (guard("analytic", [&] {
                    a->set_scene(scene_);
                    full = estimate_tiled(ColumnSource(*a, sensors_), lights_, lights_.size(), sensors_.size());
                })) {
                check_values(full);
                check_tiling(*a, full);
                check_determinism(*a, full);
            }
            check_finite(*a);
            if (report_.info.capabilities & ILP_CAP_EMISSION_PROFILES)
                ilp::estimator::check_luminaires(*a, scene_, options_.tolerance, report_.checks);
            else
                add("luminaires", true, "not checked: the estimator does not declare emission-profiles "
                                        "(luminaire goals refuse it)");
        }
        check_error_reporting();
        return std::move(report_);
    }

private:
    void add(const std::string& name, bool passed, const std::string& detail) {
        report_.checks.push_back({name, passed, detail});
    }

    // Runs f; a thrown error becomes a failed check under `name`.
    template <class F>
    bool guard(const std::string& name, F&& f) {
        try {
            f();
            return true;
        } catch (const std::exception& e) {
            add(name, false, std::string("threw: ") + e.what());
        } catch (...) {
            add(name, false, "threw a non-standard exception");
        }
        return false;
    }

    std::unique_ptr<RadianceEstimator> create_checked() {
        std::unique_ptr<RadianceEstimator> e;
        if (!guard("create", [&] { e = factory_(options_.estimator_options); })) return nullptr;
        if (!e) {
            add("create", false, "the factory returned no estimator");
            return nullptr;
        }
        const size_t n = options_.estimator_options.size();
        add("create", true,
            n == 0 ? "created with default options" : "created with " + std::to_string(n) + " option(s)");
        return e;
    }

    void check_values(const std::vector<float>& full) {
        const size_t ns = sensors_.size();
        size_t bad = first_bad(full);
        if (bad != std::string::npos) {
            add("analytic", false, "non-finite or negative value at " + entry_name(bad, ns));
            return;
        }
        const double tol = options_.tolerance;
        size_t lit = 0, away = 0, occluded[3] = {0, 0, 0}, dark[3] = {0, 0, 0}, bright[3] = {0, 0, 0};
        double worst_lit = 0, worst_away = 0;
        size_t worst_lit_at = 0, worst_away_at = 0;
        float max_expected = 0;
        for (size_t l = 0; l < lights_.size(); ++l)
            for (size_t s = 0; s < ns; ++s) max_expected = std::max(max_expected, classify(lights_[l], sensors_[s]).unshadowed);

        for (size_t l = 0; l < lights_.size(); ++l) {
            for (size_t s = 0; s < ns; ++s) {
                const Pair p = classify(lights_[l], sensors_[s]);
                if (p.ambiguous) continue;
                for (int c = 0; c < 3; ++c) {
                    const size_t k = (l * ns + s) * 3 + c;
                    const double got = full[k];
                    if (p.facing_away) {
                        ++away;
                        const double r = got / max_expected;
                        if (r > worst_away) worst_away = r, worst_away_at = k;
                    } else if (p.blocker < 0) {
                        ++lit;
                        const double r = std::fabs(got - p.unshadowed) / p.unshadowed;
                        if (r > worst_lit) worst_lit = r, worst_lit_at = k;
                    } else {
                        ++occluded[p.blocker];
                        if (got <= 1e-3 * p.unshadowed) ++dark[p.blocker];
                        else if (std::fabs(got - p.unshadowed) <= tol * p.unshadowed) ++bright[p.blocker];
                    }
                }
            }
        }
        const auto expected_at = [&](size_t k) {
            return classify(lights_[k / (3 * ns)], sensors_[(k / 3) % ns]).unshadowed;
        };
        add("analytic", worst_lit <= tol,
            std::to_string(lit) + " unoccluded values vs Φ·cosθ/(4πd²): max relative error " +
                sci(worst_lit) + " (tolerance " + sci(tol) + ")" +
                (worst_lit > tol ? "; worst at " + entry_name(worst_lit_at, ns) + ": got " +
                                       sci(full[worst_lit_at]) + ", expected " + sci(expected_at(worst_lit_at))
                                 : std::string()));
        add("back side", worst_away <= 1e-6,
            std::to_string(away) + " values where the sensor faces away: max " + sci(worst_away) +
                " of the largest lit value (must be 0)" +
                (worst_away > 1e-6 ? "; worst at " + entry_name(worst_away_at, ns) : std::string()));

        // Shadows: every occluded pair dark (yes) or every one at the unshadowed value (no).
        // The ground and one occluder are wound facing up, the other occluder facing down.
        const size_t up_occ = occluded[0] + occluded[1], down_occ = occluded[2];
        const size_t up_dark = dark[0] + dark[1], down_dark = dark[2];
        const size_t up_bright = bright[0] + bright[1], down_bright = bright[2];
        const size_t n_occ = up_occ + down_occ, n_dark = up_dark + down_dark;
        const size_t n_bright = up_bright + down_bright;
        std::string detail = std::to_string(n_occ) + " occluded values: " + std::to_string(n_dark) +
                             " dark, " + std::to_string(n_bright) + " unshadowed, " +
                             std::to_string(n_occ - n_dark - n_bright) + " neither";
        if (n_occ > 0 && n_dark == n_occ) {
            report_.shadows = true;
            add("occluder", true, "shadows: yes (" + detail + ")");
        } else if (n_occ > 0 && n_bright == n_occ) {
            report_.shadows = false;
            add("occluder", true, "shadows: no (" + detail + ")");
        } else if ((up_dark == up_occ && down_bright == down_occ) ||
                   (down_dark == down_occ && up_bright == up_occ)) {
            add("occluder", false,
                std::string("shadows only behind triangles wound facing ") +
                    (up_dark == up_occ ? "up" : "down") +
                    ": occlusion must not depend on winding (" + detail + ")");
        } else {
            add("occluder", false, "inconsistent visibility (" + detail + ")");
        }
    }

    void check_tiling(RadianceEstimator& e, const std::vector<float>& full) {
        struct Split { size_t lights, sensors; };
        const Split splits[] = {{3, 7}, {1, sensors_.size()}, {lights_.size(), 1}, {5, 16}};
        double worst = 0;
        std::string where;
        bool ok = guard("block tiling", [&] {
            for (const Split& sp : splits) {
                size_t at = 0;
                const double d = max_relative_difference(
                    full, estimate_tiled(ColumnSource(e, sensors_), lights_, sp.lights, sp.sensors), &at);
                if (d > worst) {
                    worst = d;
                    where = std::to_string(sp.lights) + " lights × " + std::to_string(sp.sensors) +
                            " sensors per block, " + entry_name(at, sensors_.size());
                }
            }
        });
        if (!ok) return;
        // Float reassociation across SIMD widths may move the last bit; anything more means the
        // result depends on the block (e.g. a random sequence seeded per call).
        add("block tiling", worst <= 1e-5,
            "4 block splits vs one block: max relative difference " + sci(worst) +
                (where.empty() ? std::string(" (identical)") : " at " + where));
    }

    void check_determinism(RadianceEstimator& a, const std::vector<float>& full) {
        double again = 0, fresh = 0;
        bool ok = guard("determinism", [&] {
            again = max_relative_difference(
                full, estimate_tiled(ColumnSource(a, sensors_), lights_, lights_.size(), sensors_.size()), nullptr);
            std::unique_ptr<RadianceEstimator> b = factory_(options_.estimator_options);
            if (!b) throw Error("the factory returned no estimator for a second instance");
            b->set_scene(scene_);
            fresh = max_relative_difference(
                full, estimate_tiled(ColumnSource(*b, sensors_), lights_, lights_.size(), sensors_.size()), nullptr);
        });
        if (!ok) return;
        add("determinism", again == 0 && fresh == 0,
            "same instance again: max relative difference " + sci(again) +
                "; a second instance: " + sci(fresh) + " (both must be 0 for the same options)");
    }

    // Extreme but legal inputs; also requests the standard error, and re-sets the sensors
    // (hosts call set_sensors more than once).
    void check_finite(RadianceEstimator& e) {
        const Vec3 up{0, 1, 0};
        std::vector<SensorPoint> sensors = {
            {{0, kSensorOffset, 5}, up},
            {{-8, kSensorOffset, -8}, up},
            {{-3, 1.0f + kSensorOffset, 0}, up},  // on top of an occluder
            {{3, 1.0f - kSensorOffset, 0}, {0, -1, 0}},  // under the other, facing it
        };
        std::vector<Vec3> lights = {
            {0, kSensorOffset + 1e-4f, 5},   // 0.1 mm above a sensor
            {4, kSensorOffset, 5},           // grazing: exactly at the sensor's height
            {-3.2f, 1.0f, 0.1f},             // in the plane of an occluder, inside it
            {3e3f, 2e3f, -4e3f},             // far away
            {0, 2, 0},
        };
        std::vector<float> err;
        std::vector<float> out;
        if (!guard("finite output", [&] {
                out = estimate_tiled(ColumnSource(e, sensors), lights, lights.size(), sensors.size(), &err);
            }))
            return;
        size_t bad = first_bad(out), bad_err = first_bad(err);
        add("finite output", bad == std::string::npos && bad_err == std::string::npos,
            bad != std::string::npos ? "irradiance not finite or negative at " + entry_name(bad, sensors.size())
            : bad_err != std::string::npos ? "standard error not finite or negative at " + entry_name(bad_err, sensors.size())
            : std::to_string(out.size()) + " values for extreme inputs (0.1 mm, grazing, in-plane, 5 km), with standard error: all finite and >= 0");
    }

    void check_error_reporting() {
        EstimatorOptions bad = options_.estimator_options;
        bad.emplace_back(kBogusOption, "1");
        try {
            std::unique_ptr<RadianceEstimator> e = factory_(bad);
            add("error reporting", false,
                std::string("an unknown option '") + kBogusOption + "=1' was accepted silently (a typo must be an error)");
        } catch (const Error& ex) {
            std::string msg = ex.what();
            const bool named = msg.find(kBogusOption) != std::string::npos;
            add("error reporting", !msg.empty(),
                "unknown option refused with: \"" + msg + "\"" +
                    (named ? std::string() : " (tip: name the offending key in the message)"));
        } catch (const std::exception& ex) {
            add("error reporting", false,
                std::string("unknown option refused, but not as ilp::Error: ") + ex.what());
        }
    }

    const EstimatorFactory& factory_;
    const ConformanceOptions& options_;
    Scene scene_;
    std::vector<Vec3> lights_;
    std::vector<SensorPoint> sensors_;
    ConformanceReport report_;
};

}  // namespace

ConformanceReport check_estimator(const EstimatorFactory& factory, const ConformanceOptions& options) {
    if (!factory) throw Error("check_estimator: no estimator factory given");
    if (!(options.tolerance > 0) || !std::isfinite(options.tolerance))
        throw Error("check_estimator: tolerance must be a positive number");
    return Checker(factory, options).run();
}

ConformanceReport check_estimator(const PluginRegistry& registry, const std::string& name,
                                  const ConformanceOptions& options) {
    bool found = false;
    for (const auto& r : registry.records()) found = found || (r.usable && r.info.name == name);
    if (!found) registry.create(name);  // throws the registry's message listing what exists
    EstimatorFactory factory = [&registry, &name](const EstimatorOptions& o) {
        return registry.create(name, o);
    };
    return check_estimator(factory, options);
}

}  // namespace ilp
