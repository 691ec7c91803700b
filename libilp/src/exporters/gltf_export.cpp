// glTF 2.0: the scene and the lights, so a design opens in Blender, three.js or any viewer.
// Conventions are in gltf.hpp and repeated in the file's asset.extras.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ilp/error.hpp"
#include "ilp/gltf.hpp"
#include "ilp/output.hpp"
#include "ilp/scene.hpp"

namespace ilp {

namespace {

constexpr double kFourPi = 4.0 * 3.14159265358979323846;
using Json = nlohmann::ordered_json;

std::string base64(const std::string& data) {
    static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    out.reserve((data.size() + 2) / 3 * 4);
    size_t i = 0;
    for (; i + 2 < data.size(); i += 3) {
        const uint32_t v = (uint32_t(uint8_t(data[i])) << 16) | (uint32_t(uint8_t(data[i + 1])) << 8) | uint8_t(data[i + 2]);
        out += k[(v >> 18) & 63];
        out += k[(v >> 12) & 63];
        out += k[(v >> 6) & 63];
        out += k[v & 63];
    }
    if (i + 1 == data.size()) {
        const uint32_t v = uint32_t(uint8_t(data[i])) << 16;
        out += k[(v >> 18) & 63];
        out += k[(v >> 12) & 63];
        out += "==";
    } else if (i + 2 == data.size()) {
        const uint32_t v = (uint32_t(uint8_t(data[i])) << 16) | (uint32_t(uint8_t(data[i + 1])) << 8);
        out += k[(v >> 18) & 63];
        out += k[(v >> 12) & 63];
        out += k[(v >> 6) & 63];
        out += '=';
    }
    return out;
}

void put_floats(std::string& bin, const float* f, size_t n) {
    const size_t at = bin.size();
    bin.resize(at + n * sizeof(float));
    std::memcpy(&bin[at], f, n * sizeof(float));  // glTF is little-endian, like every host we build for
}

// Unit quaternion (x, y, z, w) turning -Z (a glTF spot light's direction) onto `aim` (unit).
std::array<double, 4> rotation_from_minus_z(Vec3 aim) {
    const Vec3 from{0, 0, -1};
    const double c = dot(from, aim);
    if (c < -0.999999) return {1, 0, 0, 0};  // aim along +Z: half a turn about X
    const Vec3 v = cross(from, aim);
    double q[4] = {v.x, v.y, v.z, 1.0 + c};
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    return {q[0] / n, q[1] / n, q[2] / n, q[3] / n};
}

// A profile's spot cone: peak candela, and the angles (radians from the nadir) where the
// largest intensity over C falls to half and below 1 % of the peak.
struct SpotCone {
    double peak = 0, inner = 0, outer = 0;
};
SpotCone spot_cone(const Photometry& p) {
    SpotCone s;
    const size_t ng = p.gamma.size();
    std::vector<double> along(ng, 0.0);
    for (size_t c = 0; c < p.c_planes.size(); ++c)
        for (size_t g = 0; g < ng; ++g) along[g] = std::max(along[g], p.candela[c * ng + g]);
    for (double v : along) s.peak = std::max(s.peak, v);
    const double half_pi = 1.57079632679489661923;
    double inner = 0, outer = 0;
    for (size_t g = 0; g < ng; ++g) {
        const double rad = p.gamma[g] * half_pi / 90.0;
        if (along[g] >= 0.5 * s.peak) inner = std::max(inner, rad);
        if (along[g] >= 0.01 * s.peak) outer = std::max(outer, rad);
    }
    s.outer = std::clamp(outer, 1e-3, half_pi);
    s.inner = std::clamp(inner, 0.0, s.outer * 0.999);
    return s;
}

// Unit quaternion (x, y, z, w) turning `from` onto +Y.
std::vector<double> rotation_to_y(Vec3 from) {
    const Vec3 y{0, 1, 0};
    const double c = dot(from, y);
    if (c < -0.999999) return {1, 0, 0, 0};  // upside down: half a turn about X
    const Vec3 v = cross(from, y);
    double q[4] = {v.x, v.y, v.z, 1.0 + c};
    const double n = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
    return {q[0] / n, q[1] / n, q[2] / n, q[3] / n};
}

// Builds the document; `bin` receives the buffer's bytes (embedded or GLB chunk by the caller).
Json build(const Scene& scene, const LightDesign& design, const GltfOptions& options, std::string& bin) {
    Json j;
    const bool photometric = design.flux_unit == "lm";
    Json extras;
    extras["generator"] = "libilp";
    extras["goal_unit"] = design.goal_unit;
    extras["flux_unit"] = design.flux_unit;
    extras["design_error_percent"] = design.error;
    extras["light_convention"] =
        std::string("isotropic point lights; intensity = max over channels of flux / (4 pi), color = flux / max channel; ") +
        (photometric ? "flux in lm, so intensity is in candela (cd) as KHR_lights_punctual specifies"
                     : "flux in " + (design.flux_unit.empty() ? std::string("(unknown unit)") : design.flux_unit) +
                           ", so intensity is W/sr (radiometric), not candela: treat as relative brightness");
    extras["intensity_unit"] = photometric ? "cd" : (design.flux_unit == "W" ? "W/sr" : design.flux_unit + "/sr");
    j["asset"] = {{"version", "2.0"}, {"generator", "libilp"}, {"extras", extras}};
    j["extensionsUsed"] = {"KHR_lights_punctual"};
    j["scene"] = 0;

    Json nodes = Json::array();
    Json root;
    root["name"] = "ilp design";
    const Vec3 up = scene.up();
    if (std::fabs(up.y - 1.0f) > 1e-6f) root["rotation"] = rotation_to_y(up);
    Json children = Json::array();
    nodes.push_back(root);

    if (options.include_scene) {
        std::map<uint32_t, std::vector<uint32_t>> by_material;
        for (size_t t = 0; t < scene.triangle_count(); ++t) by_material[scene.triangles()[t].material].push_back(uint32_t(t));
        Json materials = Json::array(), primitives = Json::array(), accessors = Json::array(), views = Json::array();
        const auto& pos = scene.positions();
        for (const auto& [m, tris] : by_material) {
            std::vector<float> p, n;
            p.reserve(tris.size() * 9);
            n.reserve(tris.size() * 9);
            float lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
            for (uint32_t t : tris) {
                const Vec3 nrm = scene.triangle_normal(t);
                for (uint32_t vi : scene.triangles()[t].v) {
                    const Vec3 v = pos[vi];
                    for (int k = 0; k < 3; ++k) {
                        p.push_back(v[k]);
                        n.push_back(nrm[k]);
                        lo[k] = std::min(lo[k], v[k]);
                        hi[k] = std::max(hi[k], v[k]);
                    }
                }
            }
            const size_t count = tris.size() * 3;
            for (const auto* stream : {&p, &n}) {
                views.push_back({{"buffer", 0}, {"byteOffset", bin.size()}, {"byteLength", stream->size() * 4},
                                 {"target", 34962}});
                put_floats(bin, stream->data(), stream->size());
                Json a = {{"bufferView", views.size() - 1}, {"componentType", 5126}, {"count", count}, {"type", "VEC3"}};
                if (stream == &p) {
                    a["min"] = {lo[0], lo[1], lo[2]};
                    a["max"] = {hi[0], hi[1], hi[2]};
                }
                accessors.push_back(a);
            }
            const Material& mat = scene.materials()[m];
            materials.push_back({{"name", mat.name},
                                 {"pbrMetallicRoughness",
                                  {{"baseColorFactor", {mat.albedo.r, mat.albedo.g, mat.albedo.b, 1.0}},
                                   {"metallicFactor", 0.0},
                                   {"roughnessFactor", 1.0}}},
                                 {"doubleSided", true}});
            primitives.push_back({{"attributes", {{"POSITION", accessors.size() - 2}, {"NORMAL", accessors.size() - 1}}},
                                  {"material", materials.size() - 1},
                                  {"mode", 4}});
        }
        if (!primitives.empty()) {
            j["materials"] = materials;
            j["meshes"] = Json::array({{{"name", "scene"}, {"primitives", primitives}}});
            j["accessors"] = accessors;
            j["bufferViews"] = views;
            nodes.push_back({{"name", "scene"}, {"mesh", 0}});
            children.push_back(nodes.size() - 1);
        }
    }

    Json lights = Json::array();
    for (size_t l = 0; l < design.lights.size(); ++l) {
        const Light& L = design.lights[l];
        const double m = std::max({double(L.flux.r), double(L.flux.g), double(L.flux.b)});
        if (!std::isfinite(m) || m < 0)
            throw Error("glTF: light " + std::to_string(l + 1) + " has a negative or non-finite flux");
        Json light = {{"name", "light " + std::to_string(l + 1)},
                      {"type", "point"},
                      {"color", m > 0 ? Json{L.flux.r / m, L.flux.g / m, L.flux.b / m} : Json{1.0, 1.0, 1.0}},
                      {"intensity", m / kFourPi}};
        light["extras"] = {{"flux", {L.flux.r, L.flux.g, L.flux.b}}, {"flux_unit", design.flux_unit}};
        Json node = {{"name", "light " + std::to_string(l + 1)},
                     {"translation", {L.position.x, L.position.y, L.position.z}},
                     {"extensions", {{"KHR_lights_punctual", {{"light", l}}}}}};
        if (!L.luminaire.empty() && options.luminaires) {
            const int t = find_luminaire(*options.luminaires, L.luminaire);
            if (t < 0) throw Error("glTF: light " + std::to_string(l + 1) + " is a '" + L.luminaire +
                                   "', which the goal's luminaires do not name");
            const Luminaire& lu = (*options.luminaires)[size_t(t)];
            const SpotCone cone = spot_cone(lu.photometry);
            light["type"] = "spot";
            light["intensity"] = lu.photometry.flux > 0 ? cone.peak * m / lu.photometry.flux : 0.0;
            light["spot"] = {{"innerConeAngle", cone.inner}, {"outerConeAngle", cone.outer}};
            light["extras"]["luminaire"] = lu.name;
            light["extras"]["photometry"] = lu.photometry_path;
            light["extras"]["dimming"] = L.dimming;
            light["extras"]["watts"] = L.watts;
            node["rotation"] = rotation_from_minus_z(normalize(L.aim));
        }
        lights.push_back(light);
        nodes.push_back(node);
        children.push_back(nodes.size() - 1);
    }
    if (!children.empty()) nodes[0]["children"] = children;
    j["extensions"] = {{"KHR_lights_punctual", {{"lights", lights}}}};
    j["nodes"] = nodes;
    j["scenes"] = Json::array({{{"name", "ilp"}, {"nodes", {0}}}});
    return j;
}

}  // namespace

std::string design_to_gltf(const Scene& scene, const LightDesign& design, const GltfOptions& options) {
    std::string bin;
    Json j = build(scene, design, options, bin);
    if (!bin.empty())
        j["buffers"] = Json::array({{{"byteLength", bin.size()},
                                     {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
    return j.dump(1) + "\n";
}

std::string design_to_glb(const Scene& scene, const LightDesign& design, const GltfOptions& options) {
    std::string bin;
    Json j = build(scene, design, options, bin);
    if (!bin.empty()) j["buffers"] = Json::array({{{"byteLength", bin.size()}}});
    std::string json = j.dump();
    while (json.size() % 4) json += ' ';
    while (bin.size() % 4) bin += '\0';
    auto u32 = [](std::string& s, uint32_t v) {
        for (int k = 0; k < 4; ++k) s += char((v >> (8 * k)) & 0xff);
    };
    const size_t total = 12 + 8 + json.size() + (bin.empty() ? 0 : 8 + bin.size());
    if (total > 0xffffffffull) throw Error("glTF: the scene is too large for a .glb (over 4 GiB)");
    std::string out;
    out.reserve(total);
    u32(out, 0x46546C67u);  // "glTF"
    u32(out, 2);
    u32(out, uint32_t(total));
    u32(out, uint32_t(json.size()));
    u32(out, 0x4E4F534Au);  // "JSON"
    out += json;
    if (!bin.empty()) {
        u32(out, uint32_t(bin.size()));
        u32(out, 0x004E4942u);  // "BIN"
        out += bin;
    }
    return out;
}

void write_design_gltf(const std::string& path, const Scene& scene, const LightDesign& design,
                       const GltfOptions& options, const std::vector<std::string>& protected_inputs) {
    const bool glb = path.size() >= 4 && (path.compare(path.size() - 4, 4, ".glb") == 0 ||
                                          path.compare(path.size() - 4, 4, ".GLB") == 0);
    std::string data;
    try {
        data = glb ? design_to_glb(scene, design, options) : design_to_gltf(scene, design, options);
    } catch (const Error& e) {
        throw Error(path, 0, e.what());
    }
    write_file_atomic(path, data, protected_inputs);
}

}  // namespace ilp
