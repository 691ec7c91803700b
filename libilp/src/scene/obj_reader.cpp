// Wavefront OBJ reader. Our own single pass instead of OpenMesh because we need the usemtl /
// g / o names per triangle (OpenMesh keeps none) and the exact fan triangulation of every
// polygon in the file's vertex order (OpenMesh's TriMesh importer drops or duplicates
// triangles next to non-manifold edges). The scene is a triangle soup over the file's own
// vertex list, so connectivity problems (non-manifold edges, bow-ties, inconsistent winding)
// cannot lose a triangle.
//
// Degenerate (zero-area, or repeated-index) triangles are kept: the published triangle counts of
// the benchmark scenes include them (tests/unit/test_scene.cpp checks ours against those), and
// downstream area-weighted sampling never picks a zero-area triangle, so keeping them costs
// nothing and keeps triangle indices equal to the file's.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <unordered_map>
#include <vector>

#include "ilp/error.hpp"
#include "scene/file_text.hpp"
#include "scene/mesh_data.hpp"
#include "scene/mtl_reader.hpp"
#include "scene/text_scan.hpp"

namespace ilp::scene {
namespace {

// Keywords of the OBJ spec that carry nothing for a triangle scene; skipped silently.
bool is_ignored_keyword(std::string_view k) {
    static const char* const known[] = {
        "vt", "vn", "vp", "l", "p", "s", "cstype", "deg", "bmat", "step", "curv", "curv2", "surf",
        "parm", "trim", "hole", "scrv", "sp", "end", "con", "mg", "lod", "usemap", "maplib",
        "shadow_obj", "trace_obj", "ctech", "stech", "bevel", "c_interp", "d_interp", "call",
        "csh"};
    for (const char* s : known)
        if (k == s) return true;
    return false;
}

bool looks_like_keyword(std::string_view k) {
    if (k.empty() || !std::isalpha(static_cast<unsigned char>(k[0]))) return false;
    for (char c : k)
        if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_') return false;
    return true;
}

// Name -> index table that remembers first-seen order.
struct NameTable {
    std::unordered_map<std::string, uint32_t> index;
    std::vector<std::string> names;
    uint32_t get(std::string_view name) {
        auto [it, inserted] = index.try_emplace(std::string(name), static_cast<uint32_t>(names.size()));
        if (inserted) names.emplace_back(name);
        return it->second;
    }
};

struct ForwardReference {
    int line;
    long long index;  // 1-based, as written
};

// The single pass over the file's lines: vertices, faces fanned into triangles, the current
// material, group and object, the material libraries named, references still to be checked.
class ObjParse {
public:
    ObjParse(const std::string& path, float scale) : path_(path), dir_(std::filesystem::path(path).parent_path()), scale_(scale) {}

    void line(int line, std::string_view l) {
        if (l.find('\0') != std::string_view::npos) throw Error(path_, line, "binary data in a text OBJ file");
        LineScanner s(l);
        std::string_view key = s.token();
        if (key.empty()) return;
        if (key == "v") return vertex(line, s);
        if (key == "f") return face(line, s);
        if (key == "usemtl") {
            std::string_view name = s.rest();
            material_ = materials.get(name.empty() ? std::string_view("default") : name);
            return;
        }
        if (key == "g") {
            std::string_view name = s.rest();
            // "g" alone means the default group in the spec.
            g_name_.assign(name.empty() ? std::string_view("default") : name);
            have_g_ = true;
            group_ = UINT32_MAX;
            return;
        }
        if (key == "o") {
            std::string_view name = s.rest();
            o_name_.assign(name.empty() ? std::string_view("default") : name);
            have_o_ = true;
            have_g_ = false;  // a new object starts without the previous object's group
            group_ = UINT32_MAX;
            return;
        }
        if (key == "mtllib") return mtllib(s);
        if (is_ignored_keyword(key)) return;
        if (!looks_like_keyword(key))
            throw Error(path_, line, "not an OBJ statement: '" + std::string(key.substr(0, 40)) + "'");
        if (std::find(unknown_keywords_.begin(), unknown_keywords_.end(), key) == unknown_keywords_.end()) {
            unknown_keywords_.emplace_back(key);
            warn(path_ + ":" + std::to_string(line) + ": unknown OBJ statement '" + std::string(key) + "' ignored");
        }
    }

    MeshData out;
    std::vector<Rgb> colors;        // filled lazily once the first coloured vertex appears
    size_t colored_vertices = 0;
    bool colors_over_one = false;   // 0..255 colours, detected over the whole file
    NameTable materials, groups;
    std::vector<std::string> mtl_files;
    std::vector<ForwardReference> forward;

private:
    uint32_t current_group() {
        if (group_ == UINT32_MAX)
            group_ = groups.get(have_g_ ? std::string_view(g_name_)
                                        : have_o_ ? std::string_view(o_name_) : std::string_view("default"));
        return group_;
    }

    void vertex(int line, LineScanner& s) {
        float c[7];
        int n = 0;
        for (std::string_view t = s.token(); !t.empty(); t = s.token()) {
            if (n == 7) throw Error(path_, line, "too many numbers on a 'v' line");
            if (!parse_float(t, c[n])) throw Error(path_, line, "'" + std::string(t) + "' is not a number");
            if (!std::isfinite(c[n])) throw Error(path_, line, "non-finite vertex value '" + std::string(t) + "'");
            ++n;
        }
        if (n != 3 && n != 4 && n != 6 && n != 7)
            throw Error(path_, line, "a vertex needs x y z [w] or x y z r g b, got " + std::to_string(n) + " numbers");
        Vec3 p{c[0] * scale_, c[1] * scale_, c[2] * scale_};
        if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
            throw Error(path_, line, "vertex overflows after scaling");
        out.positions.push_back(p);
        if (n >= 6) {
            if (colors.size() + 1 < out.positions.size()) colors.resize(out.positions.size() - 1, Rgb(0.0f));
            for (int i = 3; i < 6; ++i) {
                if (c[i] < 0 || c[i] > 255) throw Error(path_, line, "vertex colour outside [0, 1] (or [0, 255])");
                colors_over_one = colors_over_one || c[i] > 1;
            }
            colors.emplace_back(c[3], c[4], c[5]);
            ++colored_vertices;
        } else if (!colors.empty()) {
            colors.emplace_back(0.0f);
        }
    }

    // One face vertex "i", "i/vt", "i/vt/vn" or "i//vn": the 0-based vertex index; the rest is
    // checked for shape only (no textures, and normals come from the geometry).
    uint32_t face_vertex(int line, std::string_view t, long long nv, long long& max_forward) const {
        long long i = 0;
        size_t used = parse_int_prefix(t, i);
        if (used == 0) throw Error(path_, line, "bad face vertex '" + std::string(t) + "'");
        for (size_t k = used; k < t.size(); ++k) {
            char ch = t[k];
            if (ch != '/' && ch != '-' && ch != '+' && !(ch >= '0' && ch <= '9'))
                throw Error(path_, line, "bad face vertex '" + std::string(t) + "'");
        }
        if (used < t.size() && t[used] != '/') throw Error(path_, line, "bad face vertex '" + std::string(t) + "'");
        long long idx;
        if (i > 0) {
            idx = i - 1;
            if (idx >= nv) max_forward = std::max(max_forward, i);
        } else if (i < 0) {
            idx = nv + i;
            if (idx < 0)
                throw Error(path_, line, "relative vertex index " + std::to_string(i) + " reaches before the first vertex (" +
                                             std::to_string(nv) + " defined so far)");
        } else {
            throw Error(path_, line, "vertex index 0 (OBJ indices start at 1)");
        }
        if (idx > static_cast<long long>(UINT32_MAX) - 1)
            throw Error(path_, line, "vertex index " + std::to_string(i) + " out of range");
        return static_cast<uint32_t>(idx);
    }

    void face(int line, LineScanner& s) {
        poly_.clear();
        const long long nv = static_cast<long long>(out.positions.size());
        long long max_forward = 0;
        for (std::string_view t = s.token(); !t.empty(); t = s.token()) poly_.push_back(face_vertex(line, t, nv, max_forward));
        if (poly_.size() < 3)
            throw Error(path_, line, "a face needs at least 3 vertices, got " + std::to_string(poly_.size()));
        // Forward references are legal only if the vertex appears later; checked at the end.
        if (max_forward > 0) forward.push_back({line, max_forward});
        if (material_ == UINT32_MAX) material_ = materials.get("default");
        const uint32_t g = current_group();
        for (size_t k = 1; k + 1 < poly_.size(); ++k) {
            Triangle tri;
            tri.v[0] = poly_[0];
            tri.v[1] = poly_[k];
            tri.v[2] = poly_[k + 1];
            tri.material = material_;
            tri.group = g;
            out.triangles.push_back(tri);
        }
    }

    void mtllib(LineScanner& s) {
        std::string_view rest = s.rest();
        if (rest.empty()) return;
        // A file name may contain spaces: prefer the whole rest of the line when it exists.
        if (is_readable_file((dir_ / std::string(rest)).string())) {
            mtl_files.emplace_back(rest);
        } else {
            LineScanner names(rest);
            for (std::string_view t = names.token(); !t.empty(); t = names.token()) mtl_files.emplace_back(t);
        }
    }

    const std::string& path_;
    std::filesystem::path dir_;
    float scale_;
    uint32_t material_ = UINT32_MAX, group_ = UINT32_MAX;
    std::string g_name_, o_name_;   // current `g` and `o`; `g` wins, `o` starts a new object
    bool have_g_ = false, have_o_ = false;
    std::vector<uint32_t> poly_;
    std::vector<std::string> unknown_keywords_;
};

// After the pass: forward vertex references resolved, at least one face.
void check_references(const std::string& path, const ObjParse& p) {
    const size_t nv = p.out.positions.size();
    for (const ForwardReference& f : p.forward)
        if (f.index > static_cast<long long>(nv))
            throw Error(path, f.line, "vertex index " + std::to_string(f.index) + " out of range (the file has " +
                                          std::to_string(nv) + " vertices)");
    if (p.out.triangles.empty()) throw Error(path, 0, "no faces: the file has no triangles");
}

// Vertex colours for every vertex (black where none was given), scaled from 0..255 if need be.
void finish_vertex_colours(const std::string& path, ObjParse& p) {
    const size_t nv = p.out.positions.size();
    if (p.colored_vertices == 0) return;
    p.colors.resize(nv, Rgb(0.0f));
    if (p.colors_over_one)
        for (Rgb& c : p.colors) c = Rgb(c.r / 255.0f, c.g / 255.0f, c.b / 255.0f);
    if (p.colored_vertices < nv)
        warn(path + ": " + std::to_string(nv - p.colored_vertices) + " of " + std::to_string(nv) +
             " vertices have no colour; they get black (no target light)");
    p.out.vertex_colors = std::move(p.colors);
}

// Albedo from the MTL files. A missing MTL or material degrades to 0.8 grey with one warning:
// geometry is still usable, and many exported scenes ship without their MTL.
void attach_materials(const std::string& path, ObjParse& p) {
    const std::filesystem::path dir = std::filesystem::path(path).parent_path();
    std::unordered_map<std::string, Rgb> kd;
    for (const std::string& name : p.mtl_files) {
        const std::string mtl_path = (dir / name).string();
        if (!is_readable_file(mtl_path)) {
            std::error_code ec;
            const bool there = std::filesystem::exists(mtl_path, ec);
            warn(path + ": material library '" + mtl_path + "' " +
                 (there ? "is not a readable plain file (a folder, FIFO or device?)" : "not found") +
                 "; its materials get albedo 0.8");
            continue;
        }
        p.out.other_files.push_back(mtl_path);
        for (auto& [k, v] : read_mtl(mtl_path)) kd[k] = v;
    }
    std::vector<std::string> unknown;
    for (const std::string& name : p.materials.names) {
        Material m{name, Rgb(0.8f)};
        auto it = kd.find(name);
        if (it != kd.end()) m.albedo = it->second;
        else if (name != "default" && !p.mtl_files.empty()) unknown.push_back(name);
        p.out.materials.push_back(m);
    }
    if (!unknown.empty()) {
        std::string list;
        for (size_t i = 0; i < unknown.size() && i < 8; ++i) list += (i ? ", " : "") + unknown[i];
        if (unknown.size() > 8) list += ", ...";
        warn(path + ": " + std::to_string(unknown.size()) + " material(s) not in the material library, albedo 0.8: " + list);
    } else if (p.mtl_files.empty() && (p.materials.names.size() > 1 || p.materials.names[0] != "default")) {
        warn(path + ": usemtl without mtllib; every material gets albedo 0.8");
    }
}

// Keep only names that own triangles, so every listed material / group selects something.
void keep_used_names(ObjParse& p) {
    MeshData& out = p.out;
    auto compact = [&](auto member, size_t count, auto&& keep_name) {
        std::vector<uint32_t> used(count, 0);
        for (const Triangle& t : out.triangles) used[t.*member] = 1;
        std::vector<uint32_t> remap(count, UINT32_MAX);
        uint32_t next = 0;
        for (size_t i = 0; i < count; ++i)
            if (used[i]) {
                remap[i] = next++;
                keep_name(i);
            }
        for (Triangle& t : out.triangles) t.*member = remap[t.*member];
    };
    std::vector<Material> kept_materials;
    compact(&Triangle::material, out.materials.size(), [&](size_t i) { kept_materials.push_back(out.materials[i]); });
    out.materials = std::move(kept_materials);
    compact(&Triangle::group, p.groups.names.size(), [&](size_t i) { out.groups.push_back(p.groups.names[i]); });
}

}  // namespace

MeshData read_obj(const std::string& path, float scale) {
    const std::string text = read_file_text(path);
    ObjParse p(path, scale);
    for_each_line(text, [&](int line, std::string_view l) { p.line(line, l); });
    check_references(path, p);
    finish_vertex_colours(path, p);
    attach_materials(path, p);
    keep_used_names(p);
    return std::move(p.out);
}

}  // namespace ilp::scene
