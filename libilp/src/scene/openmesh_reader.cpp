// PLY, OFF and STL through OpenMesh. Read into a PolyMesh and triangulate(): a TriMesh import
// fan-triangulates inside the importer and loses or duplicates triangles next to non-manifold
// edges, the PolyMesh route keeps every polygon (OpenMesh re-adds unconnectable ones on copies
// of their vertices).
//
// Names: one material "default" (albedo 0.8) and one group named after the file stem. Face
// colours are *not* turned into materials: in these formats a colour is much more often a
// painted value than a measured albedo, and an albedo guessed from display colours would
// silently change the lighting. A painted goal needs per-vertex colours, so face colours
// (when the file has no vertex colours) become vertex colours on unshared triangle corners.
// GCC 12 reports -Wmaybe-uninitialized inside OpenMesh's own property templates (a Vec2f
// texture-coordinate push_back instantiated by ImporterT); the warning is in OpenMesh, not
// here, and it would break -Werror builds. It must stay off for the whole file because GCC
// emits it at the end of the translation unit, after any push/pop.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "ilp/error.hpp"
#include "scene/file_text.hpp"
#include "scene/mesh_data.hpp"
#include "scene/off_body_check.hpp"
#include "scene/ply_body_check.hpp"
#include "scene/text_scan.hpp"

namespace ilp::scene {
namespace {

struct ColorTraits : public OpenMesh::DefaultTraits {
    // Float colours: OpenMesh's importer converts 8-bit colours to [0, 1] on the way in and
    // keeps float PLY colours exact.
    typedef OpenMesh::Vec3f Color;
    VertexAttributes(OpenMesh::Attributes::Color);
    FaceAttributes(OpenMesh::Attributes::Color);
};
using PolyMesh = OpenMesh::PolyMesh_ArrayKernelT<ColorTraits>;

// OpenMesh's importer stores a face's colour (or normal) even when add_face refused the face
// (an index out of range, a repeated vertex) and returned the invalid handle -1: a heap write
// just before the colour array, found by fuzz/fuzz_ply within seconds. Attributes of faces that
// were never added are dropped here instead; the face count check below then names the file.
class SafeImporter : public OpenMesh::IO::ImporterT<PolyMesh> {
public:
    using Base = OpenMesh::IO::ImporterT<PolyMesh>;
    using Base::Base;
    using Base::set_color;
    using Base::set_normal;
    void set_color(OpenMesh::FaceHandle f, const OpenMesh::Vec3uc& c) override {
        if (f.is_valid()) Base::set_color(f, c);
    }
    void set_color(OpenMesh::FaceHandle f, const OpenMesh::Vec4uc& c) override {
        if (f.is_valid()) Base::set_color(f, c);
    }
    void set_color(OpenMesh::FaceHandle f, const OpenMesh::Vec3f& c) override {
        if (f.is_valid()) Base::set_color(f, c);
    }
    void set_color(OpenMesh::FaceHandle f, const OpenMesh::Vec4f& c) override {
        if (f.is_valid()) Base::set_color(f, c);
    }
    void set_normal(OpenMesh::FaceHandle f, const OpenMesh::Vec3f& n) override {
        if (f.is_valid()) Base::set_normal(f, n);
    }
    void set_normal(OpenMesh::FaceHandle f, const OpenMesh::Vec3d& n) override {
        if (f.is_valid()) Base::set_normal(f, n);
    }
};

std::string lower(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// OpenMesh's PLY header parser writes out of bounds on header lines it does not expect (found by
// fuzz/fuzz_ply: "eleme\xff\xff...nt vertex 4"), so every header line must be one of the
// spec's, in plain text, before OpenMesh sees the file.
void validate_ply_header(const std::string& path, std::string_view header) {
    static const char* const types[] = {"char", "uchar", "short", "ushort", "int", "uint", "float", "double",
                                        "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
    auto is_type = [](std::string_view t) {
        for (const char* k : types)
            if (t == k) return true;
        return false;
    };
    bool in_element = false;
    for_each_line(header, [&](int l, std::string_view text) {
        for (char c : text)
            if (!((c >= 0x20 && c < 0x7f) || c == '\t' || c == '\r'))
                throw Error(path, l, "PLY header holds a non-text byte");
        if (l == 1) return;  // the magic, checked by the caller
        LineScanner s(text);
        std::string_view k = s.token();
        if (k.empty() || k == "comment" || k == "obj_info") return;
        auto done = [&](const char* what) {
            if (!s.token().empty()) throw Error(path, l, std::string("PLY header: extra words after the ") + what);
        };
        if (k == "format") {
            s.token();
            // OpenMesh reads the version with a stream and loops forever when it is no number
            // (fuzz_ply: "format ascii '1.0").
            float version = 0;
            std::string_view v = s.token();
            if (!parse_float(v, version) || !std::isfinite(version))
                throw Error(path, l, "PLY header: the format version '" + std::string(v) + "' is not a number (expected 1.0)");
            done("format");
        } else if (k == "element") {
            if (s.token().empty() || s.token().empty()) throw Error(path, l, "PLY header: 'element' needs a name and a count");
            done("element");
            in_element = true;
        } else if (k == "property") {
            if (!in_element) throw Error(path, l, "PLY header: a property before any element");
            std::string_view t = s.token();
            if (t == "list") {
                std::string_view a = s.token(), b = s.token();
                if (!is_type(a) || !is_type(b)) throw Error(path, l, "PLY header: unknown list property types");
            } else if (!is_type(t)) {
                throw Error(path, l, "PLY header: unknown property type '" + std::string(t) + "'");
            }
            if (s.token().empty()) throw Error(path, l, "PLY header: a property needs a name");
            done("property");
        } else {
            throw Error(path, l, "PLY header: unknown line '" + std::string(k.substr(0, 40)) + "'");
        }
    });
}

// OpenMesh trusts header counts and can allocate without bound or read past the data on a
// damaged file, so the header is sanity-checked against the file size first. Returns the face
// count the header announces (PLY, OFF), or -1 when the format has none (STL).
long long check_header(const std::string& path, const std::string& ext, const std::string& data) {
    long long faces = -1;
    const double size = static_cast<double>(data.size());
    auto too_many = [&](double count, double min_bytes_each) { return count * min_bytes_each > size; };
    if (ext == "ply") {
        if (data.compare(0, 3, "ply") != 0 || data.size() < 4 || (data[3] != '\n' && data[3] != '\r'))
            throw Error(path, 1, "not a PLY file (no 'ply' magic line)");
        size_t end = data.find("end_header");
        if (end == std::string::npos) throw Error(path, 0, "PLY header has no end_header");
        // OpenMesh loops forever on "end_header" followed by anything but a line end (fuzz_ply).
        const size_t after = end + std::strlen("end_header");
        if (data[end - 1] != '\n' || after >= data.size() ||
            !(data[after] == '\n' || (data[after] == '\r' && after + 1 < data.size() && data[after + 1] == '\n')))
            throw Error(path, 0, "PLY header: end_header must be a line of its own");
        validate_ply_header(path, std::string_view(data).substr(0, end));
        bool binary = false, format = false;
        int line = 0;
        bool fail = false;
        std::string fail_msg;
        int fail_line = 0;
        for_each_line(std::string_view(data).substr(0, end), [&](int l, std::string_view text) {
            line = l;
            if (fail) return;
            LineScanner s(text);
            std::string_view k = s.token();
            if (k == "element") {
                LineScanner e(text);
                e.token();
                if (e.token() == "face") {
                    std::string_view n = e.token();
                    long long c = -1;
                    if (parse_int_prefix(n, c) == n.size() && c >= 0) faces = c;
                }
            }
            if (k == "format") {
                std::string_view f = s.token();
                format = true;
                if (f == "binary_little_endian" || f == "binary_big_endian") binary = true;
                else if (f != "ascii") { fail = true; fail_line = l; fail_msg = "unknown PLY format '" + std::string(f) + "'"; }
            } else if (k == "element") {
                s.token();
                std::string_view n = s.token();
                long long count = -1;
                if (parse_int_prefix(n, count) != n.size() || count < 0) {
                    fail = true; fail_line = l; fail_msg = "bad element count '" + std::string(n) + "'";
                } else if (too_many(static_cast<double>(count), binary ? 1.0 : 2.0)) {
                    fail = true; fail_line = l;
                    fail_msg = "element count " + std::to_string(count) + " does not fit in the file (truncated or corrupt)";
                }
            }
        });
        (void)line;
        if (fail) throw Error(path, fail_line, fail_msg);
        if (!format) throw Error(path, 0, "PLY header has no format line");
        const size_t body = data[after] == '\n' ? after + 1 : after + 2;
        check_ply_body(path, std::string_view(data).substr(0, end), std::string_view(data).substr(body));
    } else if (ext == "off") {
        LineScanner s(std::string_view(data).substr(0, data.find('\n')));
        std::string_view magic = s.token();
        if (magic.size() < 3 || magic.substr(magic.size() - 3) != "OFF")
            throw Error(path, 1, "not an OFF file (no OFF magic)");
        if (magic.find("4") != std::string_view::npos || magic.find('n') == 0)
            throw Error(path, 1, "OFF variant '" + std::string(magic) + "' (4-D or n-D) is not supported");
        // Counts may follow on the first line or on the next non-comment line.
        std::string_view rest = std::string_view(data);
        long long counts[2] = {-1, -1};
        int found = 0;
        bool header_done = false;
        for_each_line(rest, [&](int l, std::string_view text) {
            if (header_done) return;
            LineScanner ls(text);
            if (l == 1) ls.token();
            for (std::string_view t = ls.token(); !t.empty() && found < 2; t = ls.token()) {
                long long v = -1;
                if (parse_int_prefix(t, v) != t.size() || v < 0) {
                    header_done = true;
                    return;
                }
                counts[found++] = v;
            }
            if (found == 2) header_done = true;
        });
        if (found < 2) throw Error(path, 0, "OFF header has no vertex / face counts");
        if (too_many(static_cast<double>(counts[0]) + static_cast<double>(counts[1]), 2.0))
            throw Error(path, 0, "OFF counts (" + std::to_string(counts[0]) + " vertices, " +
                                     std::to_string(counts[1]) + " faces) do not fit in the file");
        faces = counts[1];
        check_off_body(path, data);
    } else if (ext == "stl") {
        const bool ascii = data.compare(0, 5, "solid") == 0 && data.find("facet", 5) != std::string::npos;
        if (!ascii) {
            if (data.size() < 84) throw Error(path, 0, "not an STL file (too short for a binary STL)");
            uint32_t n;
            std::memcpy(&n, data.data() + 80, 4);
            if (84.0 + 50.0 * n != size)
                throw Error(path, 0, "binary STL says " + std::to_string(n) + " triangles but the file has " +
                                         std::to_string(data.size()) + " bytes (expected " +
                                         std::to_string(84ull + 50ull * n) + ")");
        }
    }
    return faces;
}

// A uniquely named file in the temporary folder, removed when this goes out of scope.
class TempFile {
public:
    TempFile() = default;
    TempFile(const TempFile&) = delete;
    TempFile& operator=(const TempFile&) = delete;
    ~TempFile() {
        if (!path_.empty()) std::remove(path_.c_str());
    }
    const std::string& create(const std::string& contents, const std::string& ext) {
        static std::atomic<unsigned> counter{0};
        std::error_code ec;
        auto dir = std::filesystem::temp_directory_path(ec);
        if (ec) dir = "/tmp";
        path_ = (dir / ("ilp-scene-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ext)).string();
        std::ofstream f(path_, std::ios::binary);
        f << contents;
        if (!f) throw Error(path_, 0, "cannot write a temporary file");
        return path_;
    }

private:
    std::string path_;
};

}  // namespace

MeshData read_openmesh(const std::string& path, float scale) {
    std::filesystem::path p(path);
    std::string ext = lower(p.extension().string());
    if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
    const std::string data = read_file_text(path);
    const long long header_faces = check_header(path, ext, data);

    // OpenMesh's OFF reader knows no '#' comments (legal in OFF): strip them into a temporary
    // copy. Reading goes through the file name, not a stream: the stream readers cannot tell
    // binary from ascii STL and miss the COFF colour flag.
    std::string om_path = path;
    TempFile stripped;
    if (ext == "off" && data.find('#') != std::string::npos &&
        data.substr(0, data.find('\n')).find("BINARY") == std::string::npos) {
        std::string clean;
        clean.reserve(data.size());
        for_each_line(data, [&](int, std::string_view l) {
            clean.append(l.substr(0, l.find('#')));
            clean.push_back('\n');
        });
        om_path = stripped.create(clean, ".off");
    }
    PolyMesh mesh;
    // STL has no standard colour; OpenMesh reports colours for STL that it never read.
    OpenMesh::IO::Options opt = ext == "stl" ? OpenMesh::IO::Options(OpenMesh::IO::Options::Default)
                                             : OpenMesh::IO::Options(OpenMesh::IO::Options::VertexColor |
                                                                     OpenMesh::IO::Options::FaceColor);
    bool ok = false;
    // OpenMesh narrates problems on its own streams ("1The reader encountered invalid faces…"
    // as a user's first line of output); every one of them is an ilp::Error or warning below,
    // so its streams stay quiet while it reads.
    struct QuietOpenMesh {
        QuietOpenMesh() {
            ::omerr().disable();
            ::omlog().disable();
            ::omout().disable();
        }
        ~QuietOpenMesh() {
            ::omerr().enable();
            ::omlog().enable();
            ::omout().enable();
        }
    } quiet;
    try {
        // read_mesh() with our importer in place of OpenMesh's (see SafeImporter).
        mesh.clear();
        SafeImporter importer(mesh);
        ok = OpenMesh::IO::IOManager().read(om_path, importer, opt);
    } catch (const std::exception& e) {
        throw Error(path, 0, std::string("OpenMesh failed: ") + e.what());
    }
    if (!ok) throw Error(path, 0, "OpenMesh could not read this " + ext + " file (malformed or unsupported)");
    // OpenMesh drops a face whose indices are out of range or repeat a vertex, with only a line
    // on stderr; a scene silently missing faces would be lit wrongly, so that is an error here
    // (the OBJ reader keeps degenerate faces, these formats cannot).
    if (header_faces > 0 && static_cast<long long>(mesh.n_faces()) < header_faces)
        throw Error(path, 0, std::to_string(header_faces - static_cast<long long>(mesh.n_faces())) + " of " +
                                 std::to_string(header_faces) + " faces could not be read: a vertex index outside 0.." +
                                 std::to_string(static_cast<long long>(mesh.n_vertices()) - 1) +
                                 ", a repeated vertex, or a malformed face line");
    if (mesh.n_faces() == 0) throw Error(path, 0, "no faces: the file has no triangles");

    const bool vcolor = ext != "stl" && opt.check(OpenMesh::IO::Options::VertexColor);
    const bool fcolor = ext != "stl" && opt.check(OpenMesh::IO::Options::FaceColor) && !vcolor;

    MeshData out;
    out.materials.push_back(Material{"default", Rgb(0.8f)});
    out.groups.push_back(p.stem().string().empty() ? "default" : p.stem().string());

    auto point = [&](PolyMesh::VertexHandle v) {
        const auto& q = mesh.point(v);
        return Vec3{q[0] * scale, q[1] * scale, q[2] * scale};
    };
    auto color = [](const OpenMesh::Vec3f& c) {
        return Rgb(std::clamp(c[0], 0.0f, 1.0f), std::clamp(c[1], 0.0f, 1.0f), std::clamp(c[2], 0.0f, 1.0f));
    };

    if (!fcolor) {
        out.positions.reserve(mesh.n_vertices());
        for (auto v : mesh.vertices()) {
            out.positions.push_back(point(v));
            if (vcolor) out.vertex_colors.push_back(color(mesh.color(v)));
        }
    }
    // Own fan over each polygon rather than mesh.triangulate(): the same triangles (triangulate()
    // fans from the face's first halfedge too) but the polygon's face colour stays at hand.
    std::vector<uint32_t> ids;
    for (auto f : mesh.faces()) {
        ids.clear();
        for (auto v : mesh.fv_range(f)) {
            if (fcolor) {
                ids.push_back(static_cast<uint32_t>(out.positions.size()));
                out.positions.push_back(point(v));
                out.vertex_colors.push_back(color(mesh.color(f)));
            } else {
                ids.push_back(static_cast<uint32_t>(v.idx()));
            }
        }
        for (size_t k = 1; k + 1 < ids.size(); ++k) {
            Triangle t;
            t.v[0] = ids[0];
            t.v[1] = ids[k];
            t.v[2] = ids[k + 1];
            out.triangles.push_back(t);
        }
    }
    for (size_t i = 0; i < out.positions.size(); ++i) {
        const Vec3& q = out.positions[i];
        if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z))
            throw Error(path, 0, "vertex " + std::to_string(i + 1) + " has a non-finite coordinate");
    }
    return out;
}

}  // namespace ilp::scene
