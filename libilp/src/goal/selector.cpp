// Surface selection by material, group, box and facing (goal regions, mounting constraints).
#include "ilp/selector.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>

#include "core/name_list.hpp"
#include "ilp/error.hpp"
#include "ilp/scene.hpp"

namespace ilp {

namespace {

bool parse_float(const std::string& s, float& out) {
    const char* b = s.c_str();
    char* e = nullptr;
    out = std::strtof(b, &e);
    if (e == b) return false;
    while (*e == ' ') ++e;
    return *e == '\0' && std::isfinite(out);
}

}  // namespace

Vec3 resolve_direction(const std::string& text, const Scene& scene) {
    if (text == "up") return scene.up();
    if (text == "down") return -scene.up();
    if (text.size() == 1 || (text.size() == 2 && (text[0] == '+' || text[0] == '-'))) {
        char axis = text.back();
        float sign = text[0] == '-' ? -1.0f : 1.0f;
        if (axis == 'x' || axis == 'X') return {sign, 0, 0};
        if (axis == 'y' || axis == 'Y') return {0, sign, 0};
        if (axis == 'z' || axis == 'Z') return {0, 0, sign};
    }
    size_t c1 = text.find(','), c2 = c1 == std::string::npos ? c1 : text.find(',', c1 + 1);
    if (c2 != std::string::npos && text.find(',', c2 + 1) == std::string::npos) {
        Vec3 d;
        if (parse_float(text.substr(0, c1), d.x) && parse_float(text.substr(c1 + 1, c2 - c1 - 1), d.y) &&
            parse_float(text.substr(c2 + 1), d.z)) {
            if (length(d) > 0) return normalize(d);
            throw Error("direction '" + text + "' has zero length");
        }
    }
    throw Error("unknown direction '" + text +
                "' (expected up, down, horizontal, +x, -x, +y, -y, +z, -z or \"x,y,z\")");
}

std::vector<uint32_t> Selector::select(const Scene& scene, const std::string& context) const {
    std::string where = context.empty() ? std::string() : context + ": ";

    auto name_mask = [&](const std::vector<std::string>& wanted, const char* what, size_t n,
                         auto find, auto name_of) {
        std::vector<char> mask;
        if (wanted.empty()) return mask;
        mask.assign(n, 0);
        for (const std::string& name : wanted) {
            int i = find(name);
            if (i < 0) {
                std::vector<std::string> names;
                for (size_t k = 0; k < n; ++k) names.push_back(name_of(k));
                throw Error(where + "unknown " + what + " '" + name + "'; " + scene.source() +
                            " has " + std::to_string(n) + " " + what + "s: " +
                            ilp::core::name_list(names, name));
            }
            mask[size_t(i)] = 1;
        }
        return mask;
    };
    std::vector<char> mat = name_mask(
        materials, "material", scene.materials().size(),
        [&](const std::string& s) { return scene.find_material(s); },
        [&](size_t k) { return scene.materials()[k].name; });
    std::vector<char> grp = name_mask(
        groups, "group", scene.groups().size(), [&](const std::string& s) { return scene.find_group(s); },
        [&](size_t k) { return scene.groups()[k]; });

    bool horizontal = facing == "horizontal";
    Vec3 dir;
    bool use_dir = !facing.empty() && !horizontal;
    if (use_dir) {
        try {
            dir = resolve_direction(facing, scene);
        } catch (const Error& e) {
            throw Error(where + "facing: " + e.what());
        }
    }
    if (!(facing_tolerance_deg >= 0 && facing_tolerance_deg <= 90))
        throw Error(where + "facing_tolerance must lie in [0, 90] degrees");
    const float rad = facing_tolerance_deg * 3.14159265358979f / 180.0f;
    const float cos_tol = std::cos(rad), sin_tol = std::sin(rad);
    const Vec3 up = scene.up();

    std::vector<uint32_t> out;
    const auto& tris = scene.triangles();
    const auto& pos = scene.positions();
    for (size_t t = 0; t < tris.size(); ++t) {
        const Triangle& tri = tris[t];
        if (!mat.empty() && !mat[tri.material]) continue;
        if (!grp.empty() && !grp[tri.group]) continue;
        if (box) {
            Vec3 c = (pos[tri.v[0]] + pos[tri.v[1]] + pos[tri.v[2]]) / 3.0f;
            if (!box->contains(c)) continue;
        }
        if (use_dir || horizontal) {
            Vec3 n = scene.triangle_normal(t);
            if (length(n) == 0) continue;  // degenerate: it faces nowhere
            if (use_dir && !(std::fabs(dot(n, dir)) >= cos_tol - 1e-6f)) continue;
            if (horizontal && !(std::fabs(dot(n, up)) <= sin_tol + 1e-6f)) continue;
        }
        out.push_back(uint32_t(t));
    }
    return out;
}

}  // namespace ilp
