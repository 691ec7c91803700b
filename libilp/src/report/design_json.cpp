// The result file: a LightDesign as JSON and back (schema "ilp-design" version 1).
//
//   { "format": "ilp-design", "version": 1,
//     "method", "estimator", "goal_unit", "flux_unit", "seed",
//     "error_percent", "error_before_refine_percent",
//     "sensor_count", "candidate_count", "initial_light_count",
//     "bound_error_percent": the NNLS optimum over every admissible candidate (null: not computed),
//     "regions": [ {"region": index, "bound_error_percent" (null: dark region or not computed),
//                   "unreachable_fraction": share of its area no light can reach} ],
//     "lights": [ {"position": [x,y,z], "flux": [r,g,b], "candidate": j} ],   // candidate -1: off-grid
//                 luminaire designs add per light "luminaire" (its name in the goal), "aim" (unit
//                 [x,y,z]), "dimming" (flux / flux_max of the brightest channel) and "watts"
//     luminaire designs: "schedule": [ {"luminaire", "photometry", "count", "flux_max", "watts"} ],
//                 "installed_watts" (the sum of the schedule's watts), "watts_per_m2" (over the
//                 goal's area)
//     "cuts": [ {"light_count", "tree_error_percent", "annealed_error_percent" (null: skipped),
//                "convergence_runs": [[error, iterations], ...]  (the annealing's best error after
//                    each iteration, run-length coded: each error holds for that many iterations),
//                "lights": [...], "annealed_lights": [...]  (only when DesignJsonOptions::cut_lights;
//                    they grow with the square of the light count)} ],
//       (read back too: "convergence": [...] uncoded, as files before the run-length code have it)
//     "timings": [ {"stage", "seconds"} ],
//     "options": { "name": "value", ... } }
//
// Floats are written with enough digits to read back bit-identical.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "core/input_file.hpp"
#include "core/json_finite.hpp"
#include "core/json_guard.hpp"
#include "ilp/error.hpp"
#include "ilp/output.hpp"

namespace ilp {

namespace {

using nlohmann::json;
using nlohmann::ordered_json;

ordered_json light_json(const Light& l) {
    ordered_json j;
    j["position"] = {l.position.x, l.position.y, l.position.z};
    j["flux"] = {l.flux.r, l.flux.g, l.flux.b};
    j["candidate"] = l.candidate;
    if (!l.luminaire.empty()) {
        j["luminaire"] = l.luminaire;
        j["aim"] = {l.aim.x, l.aim.y, l.aim.z};
        j["dimming"] = l.dimming;
        j["watts"] = l.watts;
    }
    return j;
}

ordered_json lights_json(const std::vector<Light>& lights) {
    ordered_json a = ordered_json::array();
    for (const Light& l : lights) a.push_back(light_json(l));
    return a;
}

[[noreturn]] void fail(const std::string& source, const std::string& field, const std::string& what) {
    throw Error(source, 0, "field '" + field + "': " + what);
}

const json& member(const json& j, const std::string& key, const std::string& source, const std::string& path) {
    if (!j.is_object()) fail(source, path, "expected an object");
    auto it = j.find(key);
    if (it == j.end()) fail(source, path.empty() ? key : path + "." + key, "missing");
    return *it;
}

double number(const json& j, const std::string& source, const std::string& path) {
    if (!j.is_number()) fail(source, path, "expected a number");
    return j.get<double>();
}

template <class T>
T number_or(const json& j, const std::string& key, T fallback, const std::string& source, const std::string& path) {
    auto it = j.find(key);
    if (it == j.end()) return fallback;
    return static_cast<T>(number(*it, source, path + key));
}

std::string text_or(const json& j, const std::string& key, const std::string& source) {
    auto it = j.find(key);
    if (it == j.end()) return "";
    if (!it->is_string()) fail(source, key, "expected a string");
    return it->get<std::string>();
}


template <class V>
V triple(const json& j, const std::string& source, const std::string& path) {
    if (!j.is_array() || j.size() != 3) fail(source, path, "expected an array of 3 numbers");
    V v;
    for (int k = 0; k < 3; ++k) v[k] = float(number(j[size_t(k)], source, path + "[" + std::to_string(k) + "]"));
    return v;
}

std::vector<Light> read_lights(const json& j, const std::string& source, const std::string& path) {
    if (!j.is_array()) fail(source, path, "expected an array of lights");
    if (j.size() > 100000) fail(source, path, std::to_string(j.size()) + " lights; a design holds at most 100000");
    std::vector<Light> out;
    for (size_t k = 0; k < j.size(); ++k) {
        const std::string p = path + "[" + std::to_string(k) + "]";
        Light l;
        l.position = triple<Vec3>(member(j[k], "position", source, p), source, p + ".position");
        l.flux = triple<Rgb>(member(j[k], "flux", source, p), source, p + ".flux");
        l.candidate = number_or<int64_t>(j[k], "candidate", -1, source, p + ".");
        if (j[k].contains("luminaire")) {
            const json& name = j[k]["luminaire"];
            if (!name.is_string() || name.get<std::string>().empty())
                fail(source, p + ".luminaire", "expected the luminaire's name");
            l.luminaire = name.get<std::string>();
            l.aim = triple<Vec3>(member(j[k], "aim", source, p), source, p + ".aim");
            const float len = length(l.aim);
            if (!(std::fabs(len - 1.0f) < 1e-3f)) fail(source, p + ".aim", "expected a unit vector");
            l.dimming = number_or<double>(j[k], "dimming", 0, source, p + ".");
            l.watts = number_or<double>(j[k], "watts", 0, source, p + ".");
            if (!(l.dimming >= 0 && l.dimming <= 1)) fail(source, p + ".dimming", "expected a fraction in 0 .. 1");
            if (!(l.watts >= 0 && l.watts <= 1e12)) fail(source, p + ".watts", "expected watts in 0 .. 1e12");
        }
        // A hand-made or edited design must not smuggle in what a solve never writes.
        for (int c = 0; c < 3; ++c) {
            if (!std::isfinite(l.position[c]) || std::fabs(l.position[c]) > 1e18f)
                fail(source, p + ".position", "expected finite coordinates within +-1e18 scene units");
            if (!std::isfinite(l.flux[c]) || !(l.flux[c] >= 0) || l.flux[c] > 1e15f)
                fail(source, p + ".flux", "expected fluxes in 0 .. 1e15");
        }
        out.push_back(l);
    }
    return out;
}

// Offset of the first byte that breaks UTF-8 (RFC 3629: no overlongs, no surrogates, <= U+10FFFF),
// or npos. JSON text must be UTF-8; checked here so the error names the field, not a byte index.
size_t invalid_utf8_at(const std::string& s) {
    const auto* b = reinterpret_cast<const unsigned char*>(s.data());
    const size_t n = s.size();
    for (size_t i = 0; i < n;) {
        const unsigned c = b[i];
        size_t len = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
        if (len == 0 || i + len > n) return i;
        unsigned cp = len == 1 ? c : len == 2 ? (c & 0x1F) : len == 3 ? (c & 0x0F) : (c & 0x07);
        for (size_t k = 1; k < len; ++k) {
            if ((b[i + k] & 0xC0) != 0x80) return i;
            cp = (cp << 6) | (b[i + k] & 0x3F);
        }
        const unsigned min_cp[] = {0, 0, 0x80, 0x800, 0x10000};
        if (cp < min_cp[len] || cp > 0x10FFFF || (cp >= 0xD800 && cp <= 0xDFFF)) return i;
        i += len;
    }
    return std::string::npos;
}

void require_utf8(const std::string& value, const std::string& field) {
    const size_t at = invalid_utf8_at(value);
    if (at == std::string::npos) return;
    char byte[8];
    std::snprintf(byte, sizeof byte, "0x%02X", unsigned(static_cast<unsigned char>(value[at])));
    throw Error("design: " + field + " is not valid UTF-8 (byte " + byte + " at offset " + std::to_string(at) +
                                 "); a design is JSON, which must be UTF-8: rename the file or pass a UTF-8 name");
}

}  // namespace

std::string design_to_json(const LightDesign& d, const DesignJsonOptions& options) {
    require_utf8(d.method, "method");
    require_utf8(d.estimator, "estimator");
    require_utf8(d.goal_unit, "goal_unit");
    require_utf8(d.flux_unit, "flux_unit");
    for (const StageTiming& s : d.timings) require_utf8(s.stage, "timings.stage");
    for (const Light& l : d.lights) require_utf8(l.luminaire, "lights.luminaire");
    for (const ScheduleRow& r : d.schedule) {
        require_utf8(r.luminaire, "schedule.luminaire");
        require_utf8(r.photometry, "schedule.photometry");
    }
    for (const auto& kv : d.options) {
        require_utf8(kv.first, "an option name");
        require_utf8(kv.second, "options." + kv.first);
    }
    ordered_json j;
    j["format"] = "ilp-design";
    j["version"] = 1;
    j["method"] = d.method;
    j["estimator"] = d.estimator;
    j["goal_unit"] = d.goal_unit;
    j["flux_unit"] = d.flux_unit;
    j["seed"] = d.seed;
    j["error_percent"] = d.error;
    j["error_before_refine_percent"] = d.error_before_refine;
    j["sensor_count"] = d.sensor_count;
    j["candidate_count"] = d.candidate_count;
    j["initial_light_count"] = d.initial_light_count;
    if (d.bound_error >= 0) j["bound_error_percent"] = d.bound_error;
    else j["bound_error_percent"] = nullptr;
    ordered_json regions = ordered_json::array();
    for (const RegionBound& r : d.regions) {
        ordered_json rj;
        rj["region"] = r.region;
        if (r.bound_error >= 0) rj["bound_error_percent"] = r.bound_error;
        else rj["bound_error_percent"] = nullptr;
        rj["unreachable_fraction"] = r.unreachable_fraction;
        regions.push_back(std::move(rj));
    }
    j["regions"] = std::move(regions);
    j["lights"] = lights_json(d.lights);
    if (!d.schedule.empty()) {
        ordered_json rows = ordered_json::array();
        for (const ScheduleRow& r : d.schedule) {
            ordered_json rj;
            rj["luminaire"] = r.luminaire;
            rj["photometry"] = r.photometry;
            rj["count"] = r.count;
            rj["flux_max"] = r.flux_max;
            rj["watts"] = r.watts;
            rows.push_back(std::move(rj));
        }
        j["schedule"] = std::move(rows);
        j["installed_watts"] = d.installed_watts;
        j["watts_per_m2"] = d.watts_per_m2;
    }
    ordered_json cuts = ordered_json::array();
    for (const CutRecord& c : d.cuts) {
        ordered_json cj;
        cj["light_count"] = c.light_count;
        cj["tree_error_percent"] = c.tree_error;
        if (c.annealed_error >= 0)
            cj["annealed_error_percent"] = c.annealed_error;
        else
            cj["annealed_error_percent"] = nullptr;
        ordered_json runs = ordered_json::array();
        for (size_t i = 0; i < c.convergence.size();) {
            size_t n = 1;
            while (i + n < c.convergence.size() && c.convergence[i + n] == c.convergence[i]) ++n;
            runs.push_back({c.convergence[i], n});
            i += n;
        }
        cj["convergence_runs"] = std::move(runs);
        if (options.cut_lights) {
            cj["lights"] = lights_json(c.lights);
            cj["annealed_lights"] = lights_json(c.annealed_lights);
        }
        cuts.push_back(std::move(cj));
    }
    j["cuts"] = std::move(cuts);
    ordered_json t = ordered_json::array();
    for (const StageTiming& s : d.timings) t.push_back({{"stage", s.stage}, {"seconds", s.seconds}});
    j["timings"] = std::move(t);
    ordered_json o = ordered_json::object();
    for (const auto& kv : d.options) o[kv.first] = kv.second;
    j["options"] = std::move(o);
    ilp::core::require_finite_numbers(j, "design");
    return j.dump(1) + "\n";
}

LightDesign design_from_json(const std::string& text, const std::string& source) {
    json j;
    ilp::core::check_json_structure(text, source);
    try {
        j = json::parse(text);
    } catch (const json::parse_error& e) {
        throw Error(source, 0, std::string("not valid JSON: ") + e.what());
    }
    if (!j.is_object()) throw Error(source, 0, "expected a JSON object (an ilp design)");
    if (text_or(j, "format", source) != "ilp-design") fail(source, "format", "expected \"ilp-design\"");
    if (number_or<int>(j, "version", 0, source, "") != 1) fail(source, "version", "only version 1 is understood");
    LightDesign d;
    d.method = text_or(j, "method", source);
    d.estimator = text_or(j, "estimator", source);
    d.goal_unit = text_or(j, "goal_unit", source);
    d.flux_unit = text_or(j, "flux_unit", source);
    d.seed = number_or<uint64_t>(j, "seed", 0, source, "");
    d.error = number(member(j, "error_percent", source, ""), source, "error_percent");
    d.error_before_refine = number_or<double>(j, "error_before_refine_percent", 0, source, "");
    d.sensor_count = number_or<size_t>(j, "sensor_count", 0, source, "");
    d.candidate_count = number_or<size_t>(j, "candidate_count", 0, source, "");
    d.initial_light_count = number_or<size_t>(j, "initial_light_count", 0, source, "");
    if (j.contains("bound_error_percent") && !j["bound_error_percent"].is_null())
        d.bound_error = number(j["bound_error_percent"], source, "bound_error_percent");
    if (j.contains("regions")) {
        const json& rs = j["regions"];
        if (!rs.is_array()) fail(source, "regions", "expected an array");
        for (size_t k = 0; k < rs.size(); ++k) {
            const std::string p = "regions[" + std::to_string(k) + "]";
            RegionBound r;
            r.region = uint32_t(number(member(rs[k], "region", source, p), source, p + ".region"));
            auto b = rs[k].find("bound_error_percent");
            r.bound_error = (b == rs[k].end() || b->is_null()) ? -1 : number(*b, source, p + ".bound_error_percent");
            r.unreachable_fraction = number_or<double>(rs[k], "unreachable_fraction", 0, source, p + ".");
            if (!(r.unreachable_fraction >= 0 && r.unreachable_fraction <= 1))
                fail(source, p + ".unreachable_fraction", "expected a number in [0, 1]");
            d.regions.push_back(r);
        }
    }
    d.lights = read_lights(member(j, "lights", source, ""), source, "lights");
    if (j.contains("schedule")) {
        const json& rows = j["schedule"];
        if (!rows.is_array()) fail(source, "schedule", "expected an array");
        for (size_t k = 0; k < rows.size(); ++k) {
            const std::string p = "schedule[" + std::to_string(k) + "]";
            ScheduleRow r;
            const json& name = member(rows[k], "luminaire", source, p);
            if (!name.is_string() || name.get<std::string>().empty())
                fail(source, p + ".luminaire", "expected the luminaire's name");
            r.luminaire = name.get<std::string>();
            r.photometry = text_or(rows[k], "photometry", source);
            r.count = number_or<size_t>(rows[k], "count", 0, source, p + ".");
            r.flux_max = number_or<double>(rows[k], "flux_max", 0, source, p + ".");
            r.watts = number_or<double>(rows[k], "watts", 0, source, p + ".");
            d.schedule.push_back(r);
        }
        d.installed_watts = number_or<double>(j, "installed_watts", 0, source, "");
        d.watts_per_m2 = number_or<double>(j, "watts_per_m2", 0, source, "");
    }
    if (j.contains("cuts")) {
        const json& cuts = j["cuts"];
        if (!cuts.is_array()) fail(source, "cuts", "expected an array");
        for (size_t k = 0; k < cuts.size(); ++k) {
            const std::string p = "cuts[" + std::to_string(k) + "]";
            const json& c = cuts[k];
            CutRecord r;
            r.light_count = size_t(number(member(c, "light_count", source, p), source, p + ".light_count"));
            r.tree_error = number(member(c, "tree_error_percent", source, p), source, p + ".tree_error_percent");
            auto a = c.find("annealed_error_percent");
            r.annealed_error = (a == c.end() || a->is_null()) ? -1 : number(*a, source, p + ".annealed_error_percent");
            if (c.contains("convergence_runs")) {
                // Each run's length is bounded, and so is the whole curve: a hostile count must
                // not allocate gigabytes (an annealing runs at most 10^6 iterations).
                constexpr double kMaxConvergence = 1e7;
                const json& cv = c["convergence_runs"];
                if (!cv.is_array()) fail(source, p + ".convergence_runs", "expected an array of [error, iterations] pairs");
                double total = 0;
                for (size_t i = 0; i < cv.size(); ++i) {
                    const std::string q = p + ".convergence_runs[" + std::to_string(i) + "]";
                    if (!cv[i].is_array() || cv[i].size() != 2) fail(source, q, "expected an [error, iterations] pair");
                    const double e = number(cv[i][0], source, q + "[0]");
                    const double n = number(cv[i][1], source, q + "[1]");
                    total += n;
                    if (!(n >= 1 && n == std::floor(n) && total <= kMaxConvergence))
                        fail(source, q + "[1]", "expected a whole number of iterations >= 1 (at most 1e7 in all)");
                    r.convergence.insert(r.convergence.end(), size_t(n), e);
                }
            }
            if (c.contains("convergence")) {
                const json& cv = c["convergence"];
                if (!cv.is_array()) fail(source, p + ".convergence", "expected an array of numbers");
                for (size_t i = 0; i < cv.size(); ++i)
                    r.convergence.push_back(number(cv[i], source, p + ".convergence[" + std::to_string(i) + "]"));
            }
            if (c.contains("lights")) r.lights = read_lights(c["lights"], source, p + ".lights");
            if (c.contains("annealed_lights"))
                r.annealed_lights = read_lights(c["annealed_lights"], source, p + ".annealed_lights");
            d.cuts.push_back(std::move(r));
        }
    }
    if (j.contains("timings")) {
        const json& t = j["timings"];
        if (!t.is_array()) fail(source, "timings", "expected an array");
        for (size_t k = 0; k < t.size(); ++k) {
            const std::string p = "timings[" + std::to_string(k) + "]";
            const json& stage = member(t[k], "stage", source, p);
            if (!stage.is_string()) fail(source, p + ".stage", "expected a string");
            d.timings.push_back({stage.get<std::string>(), number(member(t[k], "seconds", source, p), source, p + ".seconds")});
        }
    }
    if (j.contains("options")) {
        const json& o = j["options"];
        if (!o.is_object()) fail(source, "options", "expected an object");
        for (auto it = o.begin(); it != o.end(); ++it)
            d.options.emplace_back(it.key(), it->is_string() ? it->get<std::string>() : it->dump());
    }
    return d;
}

void write_design_json(const std::string& path, const LightDesign& design,
                       const std::vector<std::string>& protected_inputs, const DesignJsonOptions& options) {
    write_file_atomic(path, design_to_json(design, options), protected_inputs);
}

LightDesign read_design_json(const std::string& path) {
    return design_from_json(ilp::core::read_input_file(path, "design file", size_t(256) << 20), path);
}

}  // namespace ilp
