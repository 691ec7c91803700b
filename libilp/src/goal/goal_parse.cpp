// Goal files. The format, every key of it (the README copies this block):
//
// {
//   "type":        "regions" | "painted" | "ground_truth" | "requirements"  (default "regions")
//   "unit":        unit of every target, e.g. "lx", "fc", "W/m^2" (default "W/m^2"); lights come
//                  out in the matching flux unit (lx -> lm, W/m^2 -> W, fc -> lm, else unit·m^2)
//   "sensors":     total number of measurement points, 1 .. 10,000,000 (default 500); regions
//                  without their own "sensors" share it in proportion to their area
//   "seed":        non-negative integer seed of the sensor sampling (default 1)
//   "offset":      sensors sit this far off the surface along the measured side, scene units,
//                  >= 0 (default 0.001)
//   "paint_scale": painted only, > 0: target = interpolated vertex colour * paint_scale (default 1)
//   "unpainted":   painted only, [r,g,b]: a triangle with any vertex of exactly this colour is
//                  not part of the goal (so painted areas never blend with the "no goal" colour)
//   "lights":      ground_truth only, required, non-empty:
//                  [{"position": [x,y,z], "flux": 1000 or [r,g,b]}]  (finite position, flux >= 0,
//                  in the flux unit matching "unit"); with luminaires a light may name one,
//                  "luminaire": "downlight" (its flux then at most the luminaire's flux_max), and
//                  give its own "aim": "down" or [x,y,z] (default: the luminaire's aim)
//   "luminaires":  optional, the fixtures a design is made of (docs/luminaires.md):
//                  [{"name": unique label, required
//                    "photometry": ".ies or .ldt file, relative to the goal file, required
//                    "flux_max": > 0, the most a light emits (default: the file's integrated flux)
//                    "flux_min": in [0, flux_max] (default 0): a light is off or at least this
//                    "watts": >= 0, the power at flux_max, linear in dimming (default: the file's
//                             input watts scaled to flux_max, 0 when it states none)
//                    "aim": "down" (default) | [x,y,z] | "free" (within "max_tilt" degrees of
//                           down, 0 .. 90, default 45)
//                    "mount": {as placement.mount}: where lights of this type sit (default: the
//                             goal's placement)
//                    "max_count": integer >= 1, at most this many lights of this type}]
//   "placement": {                                (optional: where lights may go; the command line
//                                                  overrides each key it is given)
//       "mount":   {"material", "group", "box", "facing", "facing_tolerance", "side" as in a
//                   region, "offset": distance off the surface, > 0 (default 0.05)}: lights on
//                   these surfaces (e.g. ceilings: "facing": "down")
//       "box":     {"min": [x,y,z], "max": [x,y,z]}: lights inside this box
//       "min_distance_geometry", "min_distance_goal", "near_geometry": >= 0, as the options
//       "outside": true lets lights into the air outside the building (default false)
//       "keep_unreachable": true keeps sensors that no light can reach (default false)
//   }
//   "regions": [{                                 (regions goals: required, non-empty; painted and
//                                                  ground_truth: optional, default every triangle)
//       "name":             label used in messages and reports (default "regions[i]")
//       "material":         "floor" or ["floor", ...]   OR over names (usemtl); default any
//       "group":            "floor_kitchen" or [...]    OR over names (g / o); default any
//       "box":              {"min": [x,y,z], "max": [x,y,z]}  triangle centroid must lie inside
//       "facing":           "up" | "down" | "horizontal" | "+x" | "-z" | ... | [x,y,z]: the
//                           unoriented normal must lie within facing_tolerance of it ("horizontal":
//                           within facing_tolerance of perpendicular to up, i.e. walls); the
//                           measured side is then the one along the direction
//       "facing_tolerance": degrees, 0 .. 90 (default 30)
//       "side":             "auto" | "front" | "back" (default "auto": along "facing" when it names
//                           a direction, else the side that faces enclosed space, found by rays);
//                           "front"/"back" = the winding's normal or its opposite, overriding facing
//       "target":           regions goals only, required: irradiance >= 0 (0 = keep dark), a number
//                           or [r,g,b], in "unit"
//       "weight":           relative importance, > 0 (default 1)
//       "sensors":          explicit sensor count for this region, 1 .. 10,000,000
//     requirements goals only (instead of "target" and "weight"; docs/requirements.md):
//       "activity":         a preset: "office", "corridor", "kitchen", "bathroom", "stairs",
//                           "meeting_room" (EN 12464-1 values; the keys below override it)
//       "maintained":       Em, lx > 0: maintenance_factor * mean illuminance must reach it
//       "uniformity":       U0 minimum in [0, 1]: Emin / mean
//       "max":              lx > 0: no sensor brighter (new installation)
//       "dark":             true: every sensor at or below dark_level (no other requirement)
//   }]
//   "maintenance_factor": requirements only, in (0, 1] (default 0.8)
//   "dark_level":         requirements only, lx > 0 (default 5)
// }
//
// All criteria of a region are ANDed. Unknown keys are errors (a typo must not silently change a
// design); so are keys that the goal's type does not use.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/input_file.hpp"
#include "core/json_guard.hpp"
#include "core/json_lines.hpp"
#include "core/name_list.hpp"
#include "ilp/error.hpp"
#include "ilp/goal.hpp"

namespace ilp {

namespace {

using nlohmann::json;

constexpr long long kMaxSensors = Goal::kMaxSensors;
// Far more than any real room list, and few enough that sampling stays within seconds.
constexpr size_t kMaxRegions = 10000;
constexpr size_t kMaxGoalBytes = size_t(32) << 20;
constexpr float kMaxTarget = 1e9f;  // irradiance; daylight is about 1e5 lx
constexpr float kMaxFlux = 1e12f;
const char* const kUnits[] = {"lx", "fc", "W/m^2", "W/m2"};

class Parser {
public:
    Parser(const std::string& text, const std::string& source) : text_(text), source_(source) {}

    Goal run() {
        json root;
        ilp::core::check_json_structure(text_, source_);  // depth and duplicate keys, with their line
        try {
            root = json::parse(text_);
        } catch (const json::parse_error& e) {
            int line = 1, column = 1;
            size_t end = std::min<size_t>(e.byte == 0 ? 0 : e.byte - 1, text_.size());
            for (size_t i = 0; i < end; ++i) {
                if (text_[i] == '\n') { ++line; column = 1; } else { ++column; }
            }
            std::string what = e.what();
            // nlohmann's own text repeats a position we already give; keep its reason only.
            size_t colon = what.find(": ", what.find("parse error"));
            std::string reason = colon == std::string::npos ? what : what.substr(colon + 2);
            throw Error(source_, line, "column " + std::to_string(column) + ": malformed JSON: " + reason);
        } catch (const json::exception& e) {
            // e.g. out_of_range 406 "number overflow parsing '1e999'": no position, so find the
            // quoted token in the text.
            std::string what = e.what();
            int line = 0;
            size_t q1 = what.find('\''), q2 = q1 == std::string::npos ? q1 : what.find('\'', q1 + 1);
            if (q2 != std::string::npos) {
                size_t at = text_.find(what.substr(q1 + 1, q2 - q1 - 1));
                if (at != std::string::npos) line = 1 + int(std::count(text_.begin(), text_.begin() + long(at), '\n'));
            }
            size_t bracket = what.find("] ");
            throw Error(source_, line, "invalid JSON: " + (bracket == std::string::npos ? what : what.substr(bracket + 2)));
        }
        lines_ = ilp::core::json_lines(text_);
        if (!root.is_object()) fail("", "expected a JSON object {...} at the top level");

        Goal g;
        g.source = source_;
        check_keys(root, "", {"type", "unit", "sensors", "seed", "offset", "paint_scale", "unpainted",
                              "lights", "regions", "placement", "luminaires", "maintenance_factor", "dark_level"});
        if (root.contains("type")) {
            std::string t = string(root["type"], "type");
            if (t == "regions") g.kind = GoalKind::Regions;
            else if (t == "painted") g.kind = GoalKind::Painted;
            else if (t == "ground_truth") g.kind = GoalKind::GroundTruth;
            else if (t == "requirements") g.kind = GoalKind::Requirements;
            else fail("type", "unknown goal type '" + t + "' (expected regions, painted, ground_truth or requirements)");
        }
        const char* type_name = g.kind == GoalKind::Regions ? "regions"
                                : g.kind == GoalKind::Painted ? "painted"
                                : g.kind == GoalKind::GroundTruth ? "ground_truth" : "requirements";
        const bool requirements = g.kind == GoalKind::Requirements;
        if (requirements) g.unit = "lx";  // a standard's numbers are illuminances in lux
        if (root.contains("unit")) {
            g.unit = string(root["unit"], "unit");
            if (g.unit.empty()) fail("unit", "must not be empty");
            bool known = false;
            for (const char* u : kUnits) known = known || g.unit == u;
            if (!known) fail("unit", "unknown unit '" + g.unit + "' (expected lx, fc or W/m^2)");
            if (requirements && g.unit != "lx")
                fail("unit", "a requirements goal is in lx (got '" + g.unit + "'); leave \"unit\" out or give \"lx\"");
        }
        if (root.contains("maintenance_factor")) {
            if (!requirements) fail("maintenance_factor", only_for("requirements", type_name));
            const double mf = number(root["maintenance_factor"], "maintenance_factor");
            if (!(mf > 0 && mf <= 1)) fail("maintenance_factor", "must lie in (0, 1] (got " + json(mf).dump() + ")");
            g.maintenance_factor = mf;
        }
        if (root.contains("dark_level")) {
            if (!requirements) fail("dark_level", only_for("requirements", type_name));
            const double d = number(root["dark_level"], "dark_level");
            if (!(d > 0 && d <= kMaxTarget)) fail("dark_level", "must be > 0 lx and at most 1e9");
            g.dark_level = d;
        }
        if (root.contains("sensors")) g.sensor_count = int(count(root["sensors"], "sensors"));
        if (root.contains("seed")) {
            const json& s = root["seed"];
            if (s.is_number_unsigned()) g.seed = s.get<uint64_t>();
            else if (s.is_number_integer() && s.get<long long>() >= 0) g.seed = uint64_t(s.get<long long>());
            else fail("seed", "expected a non-negative integer");
        }
        if (root.contains("offset")) {
            g.offset = number(root["offset"], "offset");
            if (!(g.offset >= 0)) fail("offset", "must be >= 0");
        }
        if (root.contains("paint_scale")) {
            if (g.kind != GoalKind::Painted) fail("paint_scale", only_for("painted", type_name));
            g.paint_scale = number(root["paint_scale"], "paint_scale");
            if (!(g.paint_scale > 0)) fail("paint_scale", "must be > 0");
        }
        if (root.contains("unpainted")) {
            if (g.kind != GoalKind::Painted) fail("unpainted", only_for("painted", type_name));
            g.unpainted = rgb(root["unpainted"], "unpainted", false);
        }
        if (root.contains("luminaires")) g.luminaires = luminaires(root["luminaires"], "luminaires");
        if (root.contains("lights")) {
            if (g.kind != GoalKind::GroundTruth) fail("lights", only_for("ground_truth", type_name));
            const json& ls = root["lights"];
            if (!ls.is_array()) fail("lights", "expected an array of {\"position\", \"flux\"}");
            for (size_t i = 0; i < ls.size(); ++i) {
                std::string p = "lights[" + std::to_string(i) + "]";
                const json& l = ls[i];
                if (!l.is_object()) fail(p, "expected an object {\"position\": [x,y,z], \"flux\": ...}");
                check_keys(l, p, {"position", "flux", "luminaire", "aim"});
                if (!l.contains("position")) fail(p, "missing \"position\"");
                if (!l.contains("flux")) fail(p, "missing \"flux\"");
                GroundTruthLight light;
                light.position = vec3(l["position"], p + ".position");
                light.flux = rgb(l["flux"], p + ".flux", true);
                for (int k = 0; k < 3; ++k)
                    if (light.flux[k] > kMaxFlux)
                        fail(p + ".flux", "must be at most 1e12 (got " + json(double(light.flux[k])).dump() + ")");
                if (l.contains("luminaire")) {
                    const std::string name = string(l["luminaire"], p + ".luminaire");
                    light.luminaire = find_luminaire(g.luminaires, name);
                    if (light.luminaire < 0) {
                        std::string known;
                        for (const Luminaire& lu : g.luminaires) known += (known.empty() ? "" : ", ") + lu.name;
                        fail(p + ".luminaire", "no luminaire called '" + name + "' in \"luminaires\"" +
                                                   (known.empty() ? std::string(" (the goal has none)")
                                                                  : " (it has: " + known + ")"));
                    }
                    const Luminaire& lu = g.luminaires[size_t(light.luminaire)];
                    for (int k = 0; k < 3; ++k)
                        if (double(light.flux[k]) > lu.flux_max * (1 + 1e-6))
                            fail(p + ".flux", "exceeds the flux_max " + json(lu.flux_max).dump() + " of luminaire '" +
                                                  lu.name + "' (got " + json(double(light.flux[k])).dump() + ")");
                    if (l.contains("aim")) {
                        light.aim = aim_direction(l["aim"], p + ".aim", false);
                    } else if (lu.aim == AimRule::Free) {
                        fail(p, "luminaire '" + lu.name + "' is aimed \"free\": give this light its \"aim\" (\"down\" or [x,y,z])");
                    }
                } else if (l.contains("aim")) {
                    fail(p + ".aim", "only a light that names its \"luminaire\" has an aim (an isotropic point has none)");
                }
                g.lights.push_back(light);
            }
        }
        if (g.kind == GoalKind::GroundTruth && g.lights.empty())
            fail(root.contains("lights") ? "lights" : "", "a ground_truth goal needs at least one light in \"lights\"");

        if (root.contains("placement")) g.placement = placement(root["placement"], "placement");
        if (root.contains("regions")) {
            const json& rs = root["regions"];
            if (!rs.is_array()) fail("regions", "expected an array of region objects");
            if (rs.size() > kMaxRegions)
                fail("regions", "the goal has " + std::to_string(rs.size()) + " regions; at most " +
                                    std::to_string(kMaxRegions) + " (merge regions that share a target)");
            long long explicit_total = 0;
            size_t shared = 0;  // regions without their own "sensors": they share the total
            std::map<std::string, size_t> named;
            for (size_t i = 0; i < rs.size(); ++i) {
                const std::string p = "regions[" + std::to_string(i) + "]";
                g.regions.push_back(requirements ? requirement_region(rs[i], p, g) : region(rs[i], p, g.kind));
                if (g.regions.back().sensors > 0) explicit_total += g.regions.back().sensors;
                else ++shared;
                if (rs[i].is_object() && rs[i].contains("name")) {
                    const auto [it, fresh] = named.emplace(g.regions.back().name, i);
                    if (!fresh)
                        fail(p + ".name", "duplicate region name '" + g.regions.back().name + "' (regions[" +
                                              std::to_string(it->second) + "] has it too); names must be unique");
                }
            }
            if (explicit_total > kMaxSensors)
                fail("regions", "the regions ask for " + std::to_string(explicit_total) +
                                    " sensors in all; at most " + std::to_string(kMaxSensors));
            if (shared > size_t(g.sensor_count))
                fail(root.contains("sensors") ? "sensors" : "regions",
                     std::to_string(g.sensor_count) + (root.contains("sensors") ? "" : " (the default)") +
                         " sensors cannot cover the " + std::to_string(shared) +
                         " regions that share them (each region needs at least one): raise \"sensors\" or "
                         "give regions their own");
        }
        if (g.regions.empty()) {
            if (g.kind == GoalKind::Regions || requirements)
                fail(root.contains("regions") ? "regions" : "",
                     std::string("a ") + type_name + " goal needs at least one region in \"regions\"");
            GoalRegion all;  // an empty selector takes every triangle, side auto
            all.name = "all surfaces";
            g.regions.push_back(all);
        }
        return g;
    }

private:
    [[noreturn]] void fail(const std::string& path, const std::string& message) const {
        auto it = lines_.find(path);
        int line = it == lines_.end() ? 0 : it->second;
        throw Error(source_, line, path.empty() ? message : path + ": " + message);
    }

    static std::string only_for(const char* wanted, const char* actual) {
        return std::string("only a ") + wanted + " goal uses this key (this goal's type is " + actual + ")";
    }

    void check_keys(const json& obj, const std::string& path, const std::vector<std::string>& allowed) const {
        for (auto it = obj.begin(); it != obj.end(); ++it) {
            const std::string& key = it.key();
            bool ok = false;
            for (const auto& a : allowed) ok = ok || a == key;
            if (ok) continue;
            std::string best;
            size_t best_d = 3;  // suggest only near misses
            for (const auto& a : allowed) {
                size_t d = ilp::core::edit_distance(key, a);
                if (d < best_d) { best_d = d; best = a; }
            }
            std::string list;
            for (size_t i = 0; i < allowed.size(); ++i) list += (i ? ", " : "") + allowed[i];
            fail(path.empty() ? key : path + "." + key,
                 "unknown key" + (best.empty() ? std::string() : " (did you mean \"" + best + "\"?)") +
                     "; expected one of: " + list);
        }
    }

    std::string string(const json& v, const std::string& path) const {
        if (!v.is_string()) fail(path, "expected a string");
        return v.get<std::string>();
    }

    float number(const json& v, const std::string& path) const {
        if (!v.is_number()) fail(path, "expected a number");
        double d = v.get<double>();
        if (!std::isfinite(d) || std::fabs(d) > std::numeric_limits<float>::max())
            fail(path, "expected a finite number");
        return float(d);
    }

    long long count(const json& v, const std::string& path) const {
        if (!v.is_number()) fail(path, "expected an integer count");
        double d = v.get<double>();
        if (!(d == std::floor(d))) fail(path, "expected an integer count");
        if (!(d > 0 && d <= double(kMaxSensors)))
            fail(path, "must lie in 1 .. " + std::to_string(kMaxSensors));
        return (long long)d;
    }

    Vec3 vec3(const json& v, const std::string& path) const {
        if (!v.is_array() || v.size() != 3) fail(path, "expected [x, y, z]");
        Vec3 r;
        for (int k = 0; k < 3; ++k) r[k] = number(v[size_t(k)], path + "[" + std::to_string(k) + "]");
        return r;
    }

    // A scalar or [r,g,b], each finite and >= 0. JSON cannot spell NaN and the reader refuses
    // overflowing literals, but 1e300 is finite in double and not in float.
    Rgb rgb(const json& v, const std::string& path, bool scalar_ok) const {
        Rgb r;
        if (v.is_number() && scalar_ok) {
            r = Rgb(number(v, path));
        } else if (v.is_array() && v.size() == 3) {
            for (int k = 0; k < 3; ++k) {
                const json& c = v[size_t(k)];
                if (!c.is_number()) fail(path, scalar_ok ? "expected a number or [r,g,b]" : "expected [r,g,b]");
                r[k] = number(c, path + "[" + std::to_string(k) + "]");
            }
        } else {
            fail(path, scalar_ok ? "expected a number or [r,g,b]" : "expected [r,g,b]");
        }
        for (int k = 0; k < 3; ++k)
            if (!(r[k] >= 0)) fail(path, "must be >= 0 (got " + std::to_string(r[k]) + ")");
        return r;
    }

    std::vector<std::string> names(const json& v, const std::string& path) const {
        std::vector<std::string> out;
        if (v.is_string()) {
            out.push_back(v.get<std::string>());
        } else if (v.is_array() && !v.empty()) {
            for (size_t i = 0; i < v.size(); ++i) out.push_back(string(v[i], path + "[" + std::to_string(i) + "]"));
        } else {
            fail(path, "expected a name or a non-empty array of names");
        }
        return out;
    }

    // The surface criteria shared by regions and mounts (all ANDed).
    Selector selector(const json& r, const std::string& path) const {
        Selector out;
        if (r.contains("material")) out.materials = names(r["material"], path + ".material");
        if (r.contains("group")) out.groups = names(r["group"], path + ".group");
        if (r.contains("box")) out.box = box(r["box"], path + ".box");
        if (r.contains("facing")) {
            const json& f = r["facing"];
            std::string fp = path + ".facing";
            if (f.is_string()) {
                out.facing = f.get<std::string>();
                static const std::set<std::string> known = {"up", "down", "horizontal", "x", "y", "z", "+x", "+y",
                                                            "+z", "-x", "-y", "-z", "X", "Y", "Z", "+X", "+Y",
                                                            "+Z", "-X", "-Y", "-Z"};
                if (!known.count(out.facing))
                    fail(fp, "unknown direction '" + out.facing +
                                 "' (expected up, down, horizontal, +x, -x, +y, -y, +z, -z or [x,y,z])");
            } else if (f.is_array()) {
                Vec3 d = vec3(f, fp);
                if (length(d) == 0) fail(fp, "the direction has zero length");
                std::ostringstream os;
                os.precision(9);
                os << d.x << "," << d.y << "," << d.z;
                out.facing = os.str();
            } else {
                fail(fp, "expected a direction name or [x,y,z]");
            }
        }
        if (r.contains("facing_tolerance")) {
            float t = number(r["facing_tolerance"], path + ".facing_tolerance");
            if (!(t >= 0 && t <= 90)) fail(path + ".facing_tolerance", "must lie in [0, 90] degrees");
            out.facing_tolerance_deg = t;
        }
        if (r.contains("side")) {
            std::string side = string(r["side"], path + ".side");
            if (side == "auto") out.side = SideRule::Auto;
            else if (side == "front") out.side = SideRule::Front;
            else if (side == "back") out.side = SideRule::Back;
            else fail(path + ".side", "unknown side '" + side + "' (expected auto, front or back)");
        }
        return out;
    }

    float distance(const json& v, const std::string& path) const {
        float d = number(v, path);
        if (!(d >= 0)) fail(path, "must be >= 0");
        return d;
    }

    bool boolean(const json& v, const std::string& path) const {
        if (!v.is_boolean()) fail(path, "expected true or false");
        return v.get<bool>();
    }

    Bounds box(const json& b, const std::string& bp) const {
        if (!b.is_object()) fail(bp, "expected {\"min\": [x,y,z], \"max\": [x,y,z]}");
        check_keys(b, bp, {"min", "max"});
        if (!b.contains("min") || !b.contains("max")) fail(bp, "needs both \"min\" and \"max\"");
        Bounds out;
        out.lo = vec3(b["min"], bp + ".min");
        out.hi = vec3(b["max"], bp + ".max");
        if (out.empty()) fail(bp, "min must not exceed max on any axis");
        return out;
    }

    Placement placement(const json& p, const std::string& path) const {
        if (!p.is_object()) fail(path, "expected an object {\"mount\": {...}, \"box\": {...}, ...}");
        check_keys(p, path, {"mount", "box", "min_distance_geometry", "min_distance_goal", "near_geometry", "outside",
                             "keep_unreachable"});
        Placement out;
        if (p.contains("mount")) {
            const json& m = p["mount"];
            std::string mp = path + ".mount";
            if (!m.is_object()) fail(mp, "expected an object {\"material\": ..., \"facing\": \"down\", \"offset\": 0.05}");
            check_keys(m, mp, {"material", "group", "box", "facing", "facing_tolerance", "side", "offset"});
            out.mount = selector(m, mp);
            if (m.contains("offset")) {
                out.mount_offset = number(m["offset"], mp + ".offset");
                if (!(*out.mount_offset > 0)) fail(mp + ".offset", "must be > 0");
            }
        }
        if (p.contains("box")) out.box = box(p["box"], path + ".box");
        if (p.contains("min_distance_geometry"))
            out.min_distance_geometry = distance(p["min_distance_geometry"], path + ".min_distance_geometry");
        if (p.contains("min_distance_goal")) out.min_distance_goal = distance(p["min_distance_goal"], path + ".min_distance_goal");
        if (p.contains("near_geometry")) out.near_geometry = distance(p["near_geometry"], path + ".near_geometry");
        if (p.contains("outside")) out.outside = boolean(p["outside"], path + ".outside");
        if (p.contains("keep_unreachable")) out.keep_unreachable = boolean(p["keep_unreachable"], path + ".keep_unreachable");
        if (out.mount && out.near_geometry)
            fail(path, "\"mount\" and \"near_geometry\" contradict each other: choose one");
        return out;
    }

    // "down" -> nullopt (the scene's -up, known later), or a unit vector; "free" when allowed.
    std::optional<Vec3> aim_direction(const json& v, const std::string& path, bool free_ok) const {
        if (v.is_string()) {
            const std::string a = v.get<std::string>();
            if (a == "down") return std::nullopt;
            if (a == "free" && free_ok) return Vec3{0, 0, 0};
            fail(path, "unknown aim '" + a + (free_ok ? "' (expected \"down\", \"free\" or [x,y,z])"
                                                      : "' (expected \"down\" or [x,y,z])"));
        }
        if (!v.is_array()) fail(path, free_ok ? "expected \"down\", \"free\" or [x,y,z]" : "expected \"down\" or [x,y,z]");
        const Vec3 d = vec3(v, path);
        const float len = length(d);
        if (!(len > 0) || !std::isfinite(len)) fail(path, "the direction has zero length");
        return d * (1.0f / len);
    }

    double positive_number(const json& v, const std::string& path, bool zero_ok) const {
        const double d = number(v, path);
        if (zero_ok ? !(d >= 0) : !(d > 0)) fail(path, zero_ok ? "must be >= 0" : "must be > 0");
        if (d > double(kMaxFlux)) fail(path, "must be at most 1e12");
        return d;
    }

    std::vector<Luminaire> luminaires(const json& v, const std::string& path) const {
        if (!v.is_array() || v.empty())
            fail(path, "expected a non-empty array of {\"name\", \"photometry\", ...}");
        std::vector<Luminaire> out;
        namespace fs = std::filesystem;
        // Photometric files are found beside the goal file (or from the working folder for a
        // goal given as text).
        const bool in_memory = source_.empty() || source_.front() == '<';
        const fs::path base = in_memory ? fs::path() : fs::path(source_).parent_path();
        for (size_t i = 0; i < v.size(); ++i) {
            const std::string p = path + "[" + std::to_string(i) + "]";
            const json& l = v[i];
            if (!l.is_object()) fail(p, "expected an object {\"name\": ..., \"photometry\": ..., ...}");
            check_keys(l, p, {"name", "photometry", "flux_max", "flux_min", "watts", "aim", "max_tilt", "mount",
                              "max_count"});
            Luminaire lu;
            if (!l.contains("name")) fail(p, "missing \"name\"");
            lu.name = string(l["name"], p + ".name");
            if (lu.name.empty()) fail(p + ".name", "must not be empty");
            for (size_t j = 0; j < out.size(); ++j)
                if (out[j].name == lu.name)
                    fail(p + ".name", "duplicate luminaire name '" + lu.name + "' (" + path + "[" + std::to_string(j) +
                                          "] has it too); names must be unique");
            if (!l.contains("photometry")) fail(p, "missing \"photometry\" (an .ies or .ldt file)");
            const std::string file = string(l["photometry"], p + ".photometry");
            if (file.empty()) fail(p + ".photometry", "must not be empty");
            const fs::path fp(file);
            lu.photometry_path = (fp.is_absolute() || base.empty() ? fp : base / fp).lexically_normal().string();
            try {
                lu.photometry = load_photometry(lu.photometry_path);
            } catch (const Error& e) {
                fail(p + ".photometry", e.what());
            }
            if (!(lu.photometry.flux > 0) || !std::isfinite(lu.photometry.flux))
                fail(p + ".photometry", lu.photometry_path + " emits no flux");
            lu.flux_max = l.contains("flux_max") ? positive_number(l["flux_max"], p + ".flux_max", false)
                                                 : lu.photometry.flux;
            if (l.contains("flux_min")) {
                lu.flux_min = positive_number(l["flux_min"], p + ".flux_min", true);
                if (lu.flux_min > lu.flux_max)
                    fail(p + ".flux_min", "exceeds flux_max (" + json(lu.flux_max).dump() + ")");
            }
            if (l.contains("watts")) {
                lu.watts = positive_number(l["watts"], p + ".watts", true);
            } else if (lu.photometry.input_watts > 0 && std::isfinite(lu.photometry.input_watts)) {
                lu.watts = lu.photometry.input_watts * lu.flux_max / lu.photometry.flux;
            }
            if (l.contains("aim")) {
                const std::optional<Vec3> a = aim_direction(l["aim"], p + ".aim", true);
                if (!a) lu.aim = AimRule::Down;
                else if (length(*a) == 0) lu.aim = AimRule::Free;
                else { lu.aim = AimRule::Vector; lu.aim_vector = *a; }
            }
            if (lu.aim != AimRule::Down && lu.photometry.tilt_factors_line > 0)
                fail(p + ".aim", lu.photometry_path + ":" + std::to_string(lu.photometry.tilt_factors_line) +
                                     ": TILT=INCLUDE factors make the lamp's output depend on the luminaire's tilt, and "
                                     "libilp does not apply them: aim this luminaire \"down\" (as photometered) or "
                                     "use a file with TILT=NONE");
            if (l.contains("max_tilt")) {
                if (lu.aim != AimRule::Free) fail(p + ".max_tilt", "only a luminaire with \"aim\": \"free\" tilts");
                lu.max_tilt_deg = number(l["max_tilt"], p + ".max_tilt");
                if (!(lu.max_tilt_deg >= 0 && lu.max_tilt_deg <= 90)) fail(p + ".max_tilt", "must lie in [0, 90] degrees");
            }
            if (l.contains("mount")) {
                const json& m = l["mount"];
                const std::string mp = p + ".mount";
                if (!m.is_object()) fail(mp, "expected an object {\"material\": ..., \"facing\": \"down\", \"offset\": 0.05}");
                check_keys(m, mp, {"material", "group", "box", "facing", "facing_tolerance", "side", "offset"});
                lu.mount = selector(m, mp);
                if (m.contains("offset")) {
                    lu.mount_offset = number(m["offset"], mp + ".offset");
                    if (!(lu.mount_offset > 0)) fail(mp + ".offset", "must be > 0");
                }
            }
            if (l.contains("max_count")) lu.max_count = size_t(count(l["max_count"], p + ".max_count"));
            out.push_back(std::move(lu));
        }
        return out;
    }

    GoalRegion region(const json& r, const std::string& path, GoalKind kind) const {
        if (!r.is_object()) fail(path, "expected a region object {...}");
        check_keys(r, path, {"name", "material", "group", "box", "facing", "facing_tolerance", "side",
                             "target", "weight", "sensors"});
        GoalRegion out;
        out.name = r.contains("name") ? string(r["name"], path + ".name") : path;
        out.select = selector(r, path);
        if (r.contains("target")) {
            if (kind != GoalKind::Regions)
                fail(path + ".target", std::string("a ") +
                                           (kind == GoalKind::Painted ? "painted goal takes its targets from the vertex colours"
                                                                      : "ground_truth goal takes its targets from its lights") +
                                           "; remove this key");
            out.target = rgb(r["target"], path + ".target", true);
            // A target near float's range overflows the fluxes (1e38 gave inf): refuse it here.
            for (int k = 0; k < 3; ++k)
                if (out.target[k] > kMaxTarget)
                    fail(path + ".target", "must be at most 1e9 (got " + json(double(out.target[k])).dump() +
                                               "); no room needs more, check the unit");
        } else if (kind == GoalKind::Regions) {
            fail(path, "missing \"target\" (the wanted irradiance, a number or [r,g,b])");
        }
        if (r.contains("weight")) {
            out.weight = number(r["weight"], path + ".weight");
            if (!(out.weight > 0)) fail(path + ".weight", "must be > 0");
            if (out.weight > 1e6f) fail(path + ".weight", "must be at most 1e6 (a relative importance)");
        }
        if (r.contains("sensors")) out.sensors = int(count(r["sensors"], path + ".sensors"));
        return out;
    }

    // A region of a requirements goal: where (as any region), and what the standard asks there.
    GoalRegion requirement_region(const json& r, const std::string& path, const Goal& g) const {
        if (!r.is_object()) fail(path, "expected a region object {...}");
        check_keys(r, path, {"name", "material", "group", "box", "facing", "facing_tolerance", "side", "sensors",
                             "activity", "maintained", "uniformity", "max", "dark"});
        GoalRegion out;
        out.name = r.contains("name") ? string(r["name"], path + ".name") : path;
        out.select = selector(r, path);
        if (r.contains("sensors")) out.sensors = int(count(r["sensors"], path + ".sensors"));
        Requirement q;
        if (r.contains("activity")) {
            const std::string a = string(r["activity"], path + ".activity");
            const std::optional<Requirement> preset = activity_preset(a);
            if (!preset) {
                std::string list;
                for (const std::string& n : activity_names()) list += (list.empty() ? "" : ", ") + n;
                fail(path + ".activity", "unknown activity '" + a + "' (expected one of: " + list + ")");
            }
            q = *preset;
        }
        bool has_level = r.contains("activity");
        if (r.contains("maintained")) {  // the user's numbers win over the preset's
            q.maintained = number(r["maintained"], path + ".maintained");
            if (!(q.maintained > 0 && q.maintained <= kMaxTarget))
                fail(path + ".maintained", "must be > 0 lx and at most 1e9 (a dark region says \"dark\": true)");
            has_level = true;
        }
        if (r.contains("uniformity")) {
            q.uniformity = number(r["uniformity"], path + ".uniformity");
            if (!(q.uniformity >= 0 && q.uniformity <= 1))
                fail(path + ".uniformity", "must lie in [0, 1] (U0 = Emin / mean)");
        }
        if (r.contains("max")) {
            q.max = number(r["max"], path + ".max");
            if (!(*q.max > 0 && *q.max <= kMaxTarget)) fail(path + ".max", "must be > 0 lx and at most 1e9");
        }
        if (r.contains("dark")) q.dark = boolean(r["dark"], path + ".dark");
        if (q.dark) {
            if (has_level)
                fail(path + ".dark", "a dark region asks for no illuminance: remove \"maintained\" / \"activity\"");
            if (r.contains("uniformity") || r.contains("max"))
                fail(path + (r.contains("max") ? ".max" : ".uniformity"),
                     "a dark region keeps every sensor at or below dark_level; it takes no " +
                         std::string(r.contains("max") ? "max" : "uniformity"));
            q.uniformity = 0;
        } else if (!has_level) {
            fail(path, "missing \"maintained\" (lx), \"activity\" or \"dark\": true");
        } else if (q.max && *q.max < q.maintained / g.maintenance_factor) {
            fail(path + ".max", "max " + json(*q.max).dump() + " lx is below the new-installation mean the region needs (" +
                                    json(q.maintained).dump() + " / maintenance_factor " +
                                    json(g.maintenance_factor).dump() + " = " +
                                    json(q.maintained / g.maintenance_factor).dump() + " lx)");
        }
        out.target = Rgb(float(q.dark ? 0.0 : q.maintained / g.maintenance_factor));
        out.requirement = q;
        return out;
    }

    const std::string& text_;
    std::string source_;
    std::map<std::string, int> lines_;
};

}  // namespace

Goal Goal::parse(const std::string& json_text, const std::string& source_name) {
    return Parser(json_text, source_name).run();
}

Goal Goal::load(const std::string& path) {
    return parse(ilp::core::read_input_file(path, "goal file", kMaxGoalBytes), path);
}

std::optional<Requirement> activity_preset(const std::string& name) {
    // EN 12464-1 schedule of lighting requirements (docs/requirements.md gives each entry).
    struct Preset {
        const char* name;
        double maintained, uniformity;
    };
    static const Preset presets[] = {
        {"office", 500, 0.6},  {"corridor", 100, 0.4}, {"kitchen", 500, 0.6},
        {"bathroom", 200, 0.4}, {"stairs", 100, 0.4},  {"meeting_room", 500, 0.6},
    };
    for (const Preset& p : presets)
        if (name == p.name) {
            Requirement q;
            q.maintained = p.maintained;
            q.uniformity = p.uniformity;
            q.activity = p.name;
            return q;
        }
    return std::nullopt;
}

std::vector<std::string> activity_names() {
    return {"office", "corridor", "kitchen", "bathroom", "stairs", "meeting_room"};
}

std::string flux_unit_for(const std::string& goal_unit) {
    if (goal_unit == "lx") return "lm";
    if (goal_unit == "W/m^2" || goal_unit == "W/m2") return "W";
    // A foot-candle is a lumen per square foot: the flux is in lumens when the scene is in feet
    // (with a scene in metres, lm·ft^-2·m^2 would be the honest unit; we keep "lm" and say so in
    // the README, since fc goals come from imperial drawings).
    if (goal_unit == "fc") return "lm";
    return goal_unit + "\xC2\xB7m^2";  // "<unit>·m^2": irradiance times area
}

}  // namespace ilp
