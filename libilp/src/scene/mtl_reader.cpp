#include "scene/mtl_reader.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "ilp/error.hpp"
#include "scene/file_text.hpp"
#include "scene/mesh_data.hpp"
#include "scene/text_scan.hpp"

namespace ilp::scene {

namespace {

// Statements of the MTL format (and common extensions) that a Lambertian model does not use.
bool is_known_mtl_statement(std::string_view key) {
    static const char* const known[] = {"Ka", "Ks", "Ke", "Ns", "Ni", "d", "Tr", "Tf", "illum", "sharpness",
                                        "bump", "disp", "decal", "refl", "norm", "Pr", "Pm", "Ps", "Pc",
                                        "Pcr", "aniso", "anisor"};
    for (const char* k : known)
        if (key == k) return true;
    return key.substr(0, 4) == "map_";
}

}  // namespace

std::unordered_map<std::string, Rgb> read_mtl(const std::string& path) {
    const std::string text = read_file_text(path);
    std::unordered_map<std::string, Rgb> kd;
    std::string current;
    bool have_current = false;
    // A file that is no MTL at all (`mtllib scene.obj`) must not print a line per line.
    constexpr size_t kShownUnknown = 5;
    size_t unknown = 0;
    for_each_line(text, [&](int line, std::string_view l) {
        if (l.find('\0') != std::string_view::npos)
            throw Error(path, line, "binary data in a text MTL file");
        LineScanner s(l);
        std::string_view key = s.token();
        if (key.empty()) return;
        if (key == "newmtl") {
            std::string_view name = s.rest();
            if (name.empty()) throw Error(path, line, "newmtl without a name");
            current.assign(name);
            have_current = true;
            if (kd.count(current)) warn(path + ":" + std::to_string(line) + ": material '" + current +
                                        "' defined twice; the later definition wins");
            kd[current] = Rgb(0.8f);
            return;
        }
        if (key != "Kd") {  // Ka, Ks, Ns, maps...: not used by a Lambertian model
            if (!is_known_mtl_statement(key) && ++unknown > kShownUnknown) return;  // counted, said once below
            if (!is_known_mtl_statement(key)) {
                std::string k(key), hint;
                if (k.size() >= 2 && (k[0] == 'K' || k[0] == 'k') && (k[1] == 'd' || k[1] == 'D'))
                    hint = k.size() == 2 ? " (did you mean 'Kd'?)" : " (did you mean 'Kd " + k.substr(2) + "'?)";
                warn(path + ":" + std::to_string(line) + ": unknown MTL statement '" + k + "' ignored" + hint +
                     (have_current ? "; material '" + current + "' keeps its albedo" : ""));
            }
            return;
        }
        if (!have_current) throw Error(path, line, "Kd before any newmtl");
        std::string_view first = s.token();
        if (first == "spectral" || first == "xyz") {
            warn(path + ":" + std::to_string(line) + ": 'Kd " + std::string(first) +
                 "' is not supported; material '" + current + "' keeps albedo 0.8");
            return;
        }
        float c[3];
        int n = 0;
        for (std::string_view t = first; !t.empty(); t = s.token()) {
            if (n == 3) throw Error(path, line, "Kd takes at most 3 numbers");
            if (!parse_float(t, c[n]))
                throw Error(path, line, "Kd: '" + std::string(t) + "' is not a number");
            if (!std::isfinite(c[n])) throw Error(path, line, "Kd: non-finite value");
            ++n;
        }
        if (n == 0) throw Error(path, line, "Kd without a value");
        if (n == 1) c[1] = c[2] = c[0];  // the MTL spec makes g and b optional
        else if (n == 2) throw Error(path, line, "Kd needs 1 or 3 numbers, got 2");
        Rgb albedo;
        bool clamped = false;
        for (int i = 0; i < 3; ++i) {
            float v = std::clamp(c[i], 0.0f, 1.0f);
            clamped = clamped || v != c[i];
            albedo[i] = v;
        }
        if (clamped)
            warn(path + ":" + std::to_string(line) + ": Kd of '" + current +
                 "' outside [0, 1], clamped (an albedo above 1 would create energy)");
        kd[current] = albedo;
    });
    if (unknown > kShownUnknown)
        warn(path + ": " + std::to_string(unknown - kShownUnknown) + " more unknown MTL statements ignored (is it an MTL file?)");
    return kd;
}

}  // namespace ilp::scene
