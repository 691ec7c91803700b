// Scene loading: exact triangle counts and names on hand-made meshes (non-manifold, polygons,
// relative indices), vertex colours in every format that carries them, options, every error
// path, the demo apartment, and the shared real scenes against the counts their READMEs state.
#include <doctest/doctest.h>

#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ilp/error.hpp"
#include "ilp/scene.hpp"
#include "unit/test_strings.hpp"

namespace fs = std::filesystem;
using ilp::Scene;

namespace {

const std::string kMeshes = std::string(ILP_SOURCE_DIR) + "/tests/data/meshes/";

// A private temporary folder per test process, removed at exit.
struct SceneDir {
    fs::path path;
    SceneDir() {
        path = fs::temp_directory_path() / ("ilp-test-scene-" + std::to_string(::getpid()));
        fs::create_directories(path);
    }
    ~SceneDir() {
        std::error_code ec;
        fs::remove_all(path, ec);
    }
};
const fs::path& tmp() {
    static SceneDir dir;
    return dir.path;
}

std::string write_file(const std::string& name, const std::string& contents) {
    std::string p = (tmp() / name).string();
    std::ofstream f(p, std::ios::binary);
    f << contents;
    return p;
}

std::map<std::string, size_t> count_by_material(const Scene& s) {
    std::map<std::string, size_t> m;
    for (const auto& t : s.triangles()) m[s.materials()[t.material].name]++;
    return m;
}
std::map<std::string, size_t> count_by_group(const Scene& s) {
    std::map<std::string, size_t> m;
    for (const auto& t : s.triangles()) m[s.groups()[t.group]]++;
    return m;
}

// Loads and returns the error message; fails the test if no ilp::Error is thrown.
std::string load_error(const std::string& path, const ilp::SceneOptions& o = {}) {
    try {
        Scene::load(path, o);
    } catch (const ilp::Error& e) {
        return e.what();
    } catch (const std::exception& e) {
        FAIL("not an ilp::Error: " << e.what());
        return {};
    }
    FAIL("no error for " << path);
    return {};
}

using ilp_test_strings::contains;

}  // namespace

TEST_CASE("scene: OBJ non-manifold book, bow-tie and pentagon keep every triangle and name") {
    Scene s = Scene::load(kMeshes + "nonmanifold.obj");
    // 3 quads on one edge (6) + bow-tie (2) + pentagon (3).
    CHECK(s.triangle_count() == 11);
    CHECK(s.positions().size() == 18);
    auto mats = count_by_material(s);
    CHECK(mats == std::map<std::string, size_t>{{"red", 6}, {"blue", 2}, {"green", 3}});
    // `o pages` names the first object; `g bowtie` wins over it; `o poly` starts a new object.
    CHECK(count_by_group(s) == std::map<std::string, size_t>{{"pages", 6}, {"bowtie", 2}, {"poly", 3}});
    const auto& red = s.materials()[s.find_material("red")].albedo;
    CHECK(red.r == doctest::Approx(0.9f));
    CHECK(red.g == doctest::Approx(0.1f));
    const auto& green = s.materials()[s.find_material("green")].albedo;  // "Kd 0.25" = grey
    CHECK(green.r == doctest::Approx(0.25f));
    CHECK(green.b == doctest::Approx(0.25f));

    // Fan triangulation in file order: pentagon vertices 14..18 (0-based 13..17).
    const auto& t = s.triangles();
    CHECK(t[8].v[0] == 13);
    CHECK(t[8].v[1] == 14);
    CHECK(t[8].v[2] == 15);
    CHECK(t[10].v[0] == 13);
    CHECK(t[10].v[1] == 16);
    CHECK(t[10].v[2] == 17);
    // Relative indices of the bow-tie's second triangle: -5 -2 -1 with 13 vertices defined.
    CHECK(t[7].v[0] == 8);
    CHECK(t[7].v[1] == 11);
    CHECK(t[7].v[2] == 12);
    // Winding kept: the first page (1 3 4 2) lies in z = 0 with normal +z.
    CHECK(s.triangle_normal(0).z == doctest::Approx(1.0f));
    CHECK(s.triangle_area(8) + s.triangle_area(9) + s.triangle_area(10) == doctest::Approx(2.5f));  // shoelace area of the pentagon
}

TEST_CASE("scene: OBJ statements: default names, CRLF, tabs, comments, unknown material") {
    std::string p = write_file("plain.obj",
                               "# no mtllib\r\nv\t0 0 0\r\nv 1 0 0 # comment\r\nv 0 1 0\r\nv 1 1 0 1.0\r\n"
                               "vt 0 0\r\nvn 0 0 1\r\ns off\r\nf 1 2 3\r\nusemtl stone\r\ng\r\nf 2 4 3\r\n");
    Scene s = Scene::load(p);
    CHECK(s.triangle_count() == 2);
    CHECK(count_by_material(s) == std::map<std::string, size_t>{{"default", 1}, {"stone", 1}});
    CHECK(count_by_group(s) == std::map<std::string, size_t>{{"default", 2}});
    CHECK(s.albedo(1).r == doctest::Approx(0.8f));  // no MTL: default albedo, a warning only
    CHECK_FALSE(s.has_vertex_colors());

    // A missing MTL file is a warning, not an error.
    std::string q = write_file("nomtl.obj", "mtllib missing.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl x\nf 1 2 3\n");
    Scene s2 = Scene::load(q);
    CHECK(s2.materials()[0].name == "x");
    CHECK(s2.albedo(0).g == doctest::Approx(0.8f));
}

TEST_CASE("scene: OBJ vertex colours, 0..1 and 0..255") {
    Scene a = Scene::load(write_file("c01.obj", "v 0 0 0 1 0 0\nv 1 0 0 0 0.5 0\nv 0 1 0 0 0 0.25\nf 1 2 3\n"));
    REQUIRE(a.has_vertex_colors());
    CHECK(a.vertex_colors()[0].r == doctest::Approx(1.0f));
    CHECK(a.vertex_colors()[1].g == doctest::Approx(0.5f));
    CHECK(a.vertex_colors()[2].b == doctest::Approx(0.25f));

    // Any component above 1 means the file is in 0..255.
    Scene b = Scene::load(write_file("c255.obj", "v 0 0 0 255 0 0\nv 1 0 0 0 51 0\nv 0 1 0 0 0 1\nf 1 2 3\n"));
    REQUIRE(b.has_vertex_colors());
    CHECK(b.vertex_colors()[0].r == doctest::Approx(1.0f));
    CHECK(b.vertex_colors()[1].g == doctest::Approx(0.2f));
    CHECK(b.vertex_colors()[2].b == doctest::Approx(1.0f / 255.0f));
}

TEST_CASE("scene: PLY vertex colours, ascii and binary") {
    Scene a = Scene::load(kMeshes + "painted.ply");
    CHECK(a.triangle_count() == 3);  // a quad and a triangle
    REQUIRE(a.has_vertex_colors());
    CHECK(a.vertex_colors()[0].r == doctest::Approx(1.0f));
    CHECK(a.vertex_colors()[0].g == doctest::Approx(0.0f));
    CHECK(a.vertex_colors()[4].r == doctest::Approx(0.2f));
    CHECK(a.vertex_colors()[4].g == doctest::Approx(0.4f));
    CHECK(a.vertex_colors()[4].b == doctest::Approx(0.6f));
    CHECK(a.materials().size() == 1);
    CHECK(a.materials()[0].name == "default");
    CHECK(a.groups() == std::vector<std::string>{"painted"});

    // Binary little-endian: float xyz + uchar rgb, faces as uchar count + int indices.
    std::string bin =
        "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
        "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
        "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
    const float pos[4][3] = {{0, 0, 0}, {2, 0, 0}, {2, 0, 2}, {0, 0, 2}};
    const uint8_t col[4][3] = {{10, 20, 30}, {255, 0, 0}, {0, 255, 0}, {0, 0, 255}};
    for (int i = 0; i < 4; ++i) {
        bin.append(reinterpret_cast<const char*>(pos[i]), 12);
        bin.append(reinterpret_cast<const char*>(col[i]), 3);
    }
    bin.push_back(4);
    for (int32_t i : {0, 3, 2, 1}) bin.append(reinterpret_cast<const char*>(&i), 4);
    Scene b = Scene::load(write_file("painted_bin.ply", bin));
    CHECK(b.triangle_count() == 2);
    REQUIRE(b.has_vertex_colors());
    CHECK(b.vertex_colors()[0].r == doctest::Approx(10.0f / 255));
    CHECK(b.vertex_colors()[0].b == doctest::Approx(30.0f / 255));
    CHECK(b.vertex_colors()[3].b == doctest::Approx(1.0f));
    // Winding 0 3 2 1 in the x-z plane faces +y; total area 4.
    CHECK(b.triangle_normal(0).y == doctest::Approx(1.0f));
    CHECK(b.triangle_area(0) + b.triangle_area(1) == doctest::Approx(4.0f));
}

TEST_CASE("scene: PLY face colours become per-corner vertex colours") {
    std::string p = write_file("facecol.ply",
                               "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                               "property float z\nelement face 2\nproperty list uchar int vertex_indices\n"
                               "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n"
                               "0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2 255 0 0\n3 0 2 3 0 0 255\n");
    Scene s = Scene::load(p);
    REQUIRE(s.triangle_count() == 2);
    REQUIRE(s.has_vertex_colors());
    for (int k = 0; k < 3; ++k) {
        CHECK(s.vertex_colors()[s.triangles()[0].v[k]].r == doctest::Approx(1.0f));
        CHECK(s.vertex_colors()[s.triangles()[1].v[k]].b == doctest::Approx(1.0f));
        CHECK(s.vertex_colors()[s.triangles()[1].v[k]].r == doctest::Approx(0.0f));
    }
}

TEST_CASE("scene: OFF (with comments, COFF colours) and STL (ascii, binary)") {
    Scene off = Scene::load(kMeshes + "quad_tri.off");
    CHECK(off.triangle_count() == 3);
    CHECK(off.groups()[0] == "quad_tri");
    CHECK_FALSE(off.has_vertex_colors());

    Scene coff = Scene::load(write_file("col.off", "COFF\n3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n"
                                                   "0 1 0 0 0 255 255\n3 0 1 2\n"));
    REQUIRE(coff.has_vertex_colors());
    CHECK(coff.vertex_colors()[1].g == doctest::Approx(1.0f));

    Scene stl = Scene::load(kMeshes + "tetra.stl");
    CHECK(stl.triangle_count() == 4);
    CHECK(stl.positions().size() == 4);  // STL repeats corners; OpenMesh merges them
    CHECK_FALSE(stl.has_vertex_colors());
    float area = 0;
    for (size_t t = 0; t < 4; ++t) area += stl.triangle_area(t);
    CHECK(area == doctest::Approx(1.5f + std::sqrt(3.0f) / 2));

    std::string bin(80, ' ');
    uint32_t n = 2;
    bin.append(reinterpret_cast<const char*>(&n), 4);
    const float tris[2][12] = {{0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 0, 1, 1, 0, 0, 1, 1, 0, 0, 1, 0}};
    for (const auto& t : tris) {
        bin.append(reinterpret_cast<const char*>(t), 48);
        bin.append(2, '\0');
    }
    Scene b = Scene::load(write_file("two.stl", bin));
    CHECK(b.triangle_count() == 2);
    CHECK(b.bounds().hi.x == doctest::Approx(1.0f));
}

TEST_CASE("scene: extension is case-insensitive") {
    fs::copy_file(kMeshes + "painted.ply", tmp() / "UPPER.PLY", fs::copy_options::overwrite_existing);
    CHECK(Scene::load((tmp() / "UPPER.PLY").string()).triangle_count() == 3);
    fs::copy_file(kMeshes + "nonmanifold.obj", tmp() / "nonmanifold.OBJ", fs::copy_options::overwrite_existing);
    fs::copy_file(kMeshes + "nonmanifold.mtl", tmp() / "nonmanifold.mtl", fs::copy_options::overwrite_existing);
    Scene s = Scene::load((tmp() / "nonmanifold.OBJ").string());
    CHECK(s.triangle_count() == 11);
    CHECK(s.albedo(0).r == doctest::Approx(0.9f));
}

TEST_CASE("scene: scale multiplies coordinates, up axis is recorded, frame unchanged") {
    ilp::SceneOptions o;
    o.scale = 0.01f;
    o.up = ilp::UpAxis::Z;
    Scene s = Scene::load(kMeshes + "nonmanifold.obj", o);
    CHECK(s.bounds().lo.x == doctest::Approx(-0.01f));
    CHECK(s.bounds().hi.x == doctest::Approx(0.04f));
    CHECK(s.bounds().hi.z == doctest::Approx(0.05f));  // no rotation: z stays z
    CHECK(s.up() == ilp::Vec3(0, 0, 1));
    CHECK(s.triangle_area(8) + s.triangle_area(9) + s.triangle_area(10) == doctest::Approx(2.5e-4f));

    o.up = ilp::UpAxis::NegY;
    o.scale = 2;
    Scene p = Scene::load(kMeshes + "painted.ply", o);
    CHECK(p.up() == ilp::Vec3(0, -1, 0));
    CHECK(p.bounds().hi.x == doctest::Approx(4.0f));

    o.scale = 0;
    CHECK(contains(load_error(kMeshes + "painted.ply", o), "painted.ply"));
    o.scale = NAN;
    CHECK(contains(load_error(kMeshes + "painted.ply", o), "scale"));
}

TEST_CASE("scene: file-level errors name the file") {
    std::string missing = (tmp() / "does-not-exist.obj").string();
    CHECK(contains(load_error(missing), "does-not-exist.obj"));
    fs::create_directories(tmp() / "folder.obj");
    CHECK(contains(load_error((tmp() / "folder.obj").string()), "folder.obj"));
    std::string unknown = write_file("scene.xyz", "v 0 0 0\n");
    std::string msg = load_error(unknown);
    CHECK(contains(msg, "scene.xyz"));
    CHECK(contains(msg, ".obj"));  // says what is supported
    CHECK(contains(load_error(write_file("noext", "v 0 0 0\n")), "noext"));

    CHECK(contains(load_error(write_file("empty.obj", "")), "empty.obj"));
    CHECK(contains(load_error(write_file("verts.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n")), "no triangles"));
    CHECK(contains(load_error(write_file("verts.ply",
                                         "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"
                                         "property float y\nproperty float z\nend_header\n0 0 0\n")),
                   "verts.ply"));
    CHECK(contains(load_error(write_file("nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n")), "nan.off"));
}

TEST_CASE("scene: OBJ syntax errors give file:line") {
    struct Case {
        const char* name;
        const char* text;
        int line;
        const char* says;
    };
    const Case cases[] = {
        {"range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", 4, "out of range"},
        {"rel.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\n", 3, "relative"},
        {"zero.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n\nf 0 1 2\n", 5, "index 0"},
        {"two.obj", "v 0 0 0\nv 1 0 0\nf 1 2\n", 3, "at least 3"},
        {"word.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", 4, "bad face vertex"},
        {"slash.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3a/1\n", 4, "bad face vertex"},
        {"nanv.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", 2, "non-finite"},
        {"infv.obj", "v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n", 2, "non-finite"},
        {"short.obj", "v 0 0\n", 1, "x y z"},
        {"text.obj", "v 0 zero 0\n", 1, "not a number"},
        {"junk.obj", "v 0 0 0\n%%% junk\n", 2, "not an OBJ statement"},
        {"badcol.obj", "v 0 0 0 -1 0 0\n", 1, "colour"},
    };
    for (const Case& c : cases) {
        CAPTURE(c.name);
        std::string msg = load_error(write_file(c.name, c.text));
        CHECK(contains(msg, std::string(c.name) + ":" + std::to_string(c.line) + ":"));
        CHECK(contains(msg, c.says));
    }
    // A forward reference is legal when the vertex comes later in the file...
    CHECK(Scene::load(write_file("fwd.obj", "f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n")).triangle_count() == 1);
    // ...and reported at the face's line when it never does.
    CHECK(contains(load_error(write_file("fwd2.obj", "v 0 0 0\nf 1 2 3\nv 1 0 0\n")), "fwd2.obj:2:"));
}

TEST_CASE("scene: a malformed MTL line is an error with the MTL's file:line") {
    write_file("bad.mtl", "newmtl a\nKd 0.5 0.5 0.5\n\nnewmtl b\nKd 0.5 abc 0.5\n");
    std::string msg = load_error(write_file("usesbad.obj", "mtllib bad.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl a\nf 1 2 3\n"));
    CHECK(contains(msg, "bad.mtl:5:"));
    write_file("early.mtl", "Kd 0.5 0.5 0.5\n");
    CHECK(contains(load_error(write_file("usesearly.obj", "mtllib early.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")),
                   "early.mtl:1:"));
    // An albedo above 1 is clamped (with a warning), so the scene stays physical.
    write_file("bright.mtl", "newmtl glow\nKd 1.5 0.5 0.5\n");
    Scene s = Scene::load(write_file("usesbright.obj", "mtllib bright.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl glow\nf 1 2 3\n"));
    CHECK(s.albedo(0).r == doctest::Approx(1.0f));
    CHECK(s.albedo(0).g == doctest::Approx(0.5f));
}

TEST_CASE("scene: garbage never crashes, always an ilp::Error naming the file") {
    std::mt19937 rng(7);
    for (const char* ext : {"obj", "ply", "off", "stl"}) {
        for (int k = 0; k < 4; ++k) {
            std::string junk(k == 0 ? 0 : 37 * k * k, '\0');
            for (char& c : junk) c = static_cast<char>(rng() & 0xff);
            std::string name = "garbage" + std::to_string(k) + "." + ext;
            CAPTURE(name);
            CHECK(contains(load_error(write_file(name, junk)), name));
        }
    }
    // Headers that lie about their size must not make OpenMesh allocate or read without bound.
    CHECK(contains(load_error(write_file("huge.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\n"
                                                     "property float x\nproperty float y\nproperty float z\n"
                                                     "end_header\n")),
                   "huge.ply"));
    CHECK(contains(load_error(write_file("huge.off", "OFF\n900000000 900000000 0\n0 0 0\n")), "huge.off"));
    std::string stl(80, 's');
    uint32_t n = 1000000;
    stl.append(reinterpret_cast<const char*>(&n), 4);
    CHECK(contains(load_error(write_file("short.stl", stl)), "short.stl"));
    CHECK(contains(load_error(write_file("trunc.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n"
                                                      "property float y\nproperty float z\nelement face 1\n"
                                                      "property list uchar int vertex_indices\nend_header\n0 0 0\n")),
                   "trunc.ply"));
}

TEST_CASE("scene: the demo apartment loads with its rooms, names and orientation") {
    Scene s = Scene::load(std::string(ILP_SOURCE_DIR) + "/demo/apartment.obj");
    CHECK(s.triangle_count() == 2316);
    CHECK(s.bounds().lo.x == doctest::Approx(0.0f));
    CHECK(s.bounds().lo.y == doctest::Approx(0.0f));
    CHECK(s.bounds().hi.x == doctest::Approx(12.0f));
    CHECK(s.bounds().hi.y == doctest::Approx(2.6f));
    CHECK(s.bounds().hi.z == doctest::Approx(9.0f));
    for (const char* m : {"floor", "ceiling", "wall", "furniture"}) CHECK_MESSAGE(s.find_material(m) >= 0, m);
    CHECK(s.materials().size() == 4);
    CHECK(s.albedo(0).r == doctest::Approx(0.75f));  // the first triangles are walls
    const char* rooms[] = {"living", "kitchen", "bedroom", "study", "bath", "corridor"};
    auto groups = count_by_group(s);
    CHECK(groups.size() == 14);
    CHECK(groups["walls"] > 0);
    CHECK(groups["furniture"] == 7 * 12);
    std::map<std::string, double> floor_area;
    for (size_t t = 0; t < s.triangle_count(); ++t) {
        const std::string& g = s.groups()[s.triangles()[t].group];
        const std::string& m = s.materials()[s.triangles()[t].material].name;
        if (g.rfind("floor_", 0) == 0) {
            CHECK(m == "floor");
            CHECK(s.triangle_normal(t).y == doctest::Approx(1.0f));
            floor_area[g] += s.triangle_area(t);
        } else if (g.rfind("ceiling_", 0) == 0) {
            CHECK(m == "ceiling");
            CHECK(s.triangle_normal(t).y == doctest::Approx(-1.0f));
        }
    }
    for (const char* r : rooms) {
        CHECK_MESSAGE(groups["floor_" + std::string(r)] > 0, r);
        CHECK_MESSAGE(groups["ceiling_" + std::string(r)] > 0, r);
    }
    // Living room: 7.35 x 4.15 less sofa (2.2 x 0.9) and table (1.5 x 0.9), plus two door sills.
    CHECK(floor_area["floor_living"] == doctest::Approx(7.35 * 4.15 - 1.98 - 1.35 + 2 * 0.09).epsilon(1e-4));
    CHECK(floor_area["floor_corridor"] == doctest::Approx(11.8 * 1.1).epsilon(1e-4));
}

namespace {

// Brute-force segment test (Moller-Trumbore) against every triangle: fine for 2,316 triangles
// and independent of the ray-tracing code under test elsewhere.
bool segment_blocked(const Scene& s, ilp::Vec3 a, ilp::Vec3 b) {
    const ilp::Vec3 d = b - a;
    for (const auto& t : s.triangles()) {
        const ilp::Vec3 p0 = s.positions()[t.v[0]], e1 = s.positions()[t.v[1]] - p0, e2 = s.positions()[t.v[2]] - p0;
        const ilp::Vec3 h = ilp::cross(d, e2);
        const float det = ilp::dot(e1, h);
        if (std::fabs(det) < 1e-12f) continue;
        const ilp::Vec3 o = a - p0;
        const float u = ilp::dot(o, h) / det;
        if (u < 0 || u > 1) continue;
        const ilp::Vec3 q = ilp::cross(o, e1);
        const float v = ilp::dot(d, q) / det;
        if (v < 0 || u + v > 1) continue;
        const float tt = ilp::dot(e2, q) / det;
        if (tt > 1e-4f && tt < 1 - 1e-4f) return true;
    }
    return false;
}

}  // namespace

TEST_CASE("scene: demo apartment rooms are separated by solid walls and joined by doors") {
    Scene s = Scene::load(std::string(ILP_SOURCE_DIR) + "/demo/apartment.obj");
    using ilp::Vec3;
    // Through the living | kitchen door (centre z = 2.2, 0.9 wide, 2.1 high): clear below the
    // lintel, blocked above it and beside the opening.
    CHECK_FALSE(segment_blocked(s, Vec3(6.5f, 1.0f, 2.2f), Vec3(8.5f, 1.0f, 2.2f)));
    CHECK(segment_blocked(s, Vec3(6.5f, 2.3f, 2.2f), Vec3(8.5f, 2.3f, 2.2f)));
    CHECK(segment_blocked(s, Vec3(6.5f, 1.0f, 1.6f), Vec3(8.5f, 1.0f, 1.6f)));
    // Living -> corridor through the door at x = 3.4; bedroom -> corridor at x = 2.4.
    CHECK_FALSE(segment_blocked(s, Vec3(3.4f, 1.0f, 3.8f), Vec3(3.4f, 1.0f, 4.9f)));
    CHECK_FALSE(segment_blocked(s, Vec3(2.4f, 1.0f, 4.9f), Vec3(2.4f, 1.0f, 6.0f)));
    // No straight line from the living room into the bedroom, nor out of the building.
    CHECK(segment_blocked(s, Vec3(1.0f, 1.3f, 2.0f), Vec3(3.8f, 1.3f, 7.0f)));
    // ...but a line that threads both doors (x = 3.1 at z = 4.3, x = 2.8 at z = 5.5) is clear.
    CHECK_FALSE(segment_blocked(s, Vec3(3.7f, 1.3f, 2.2f), Vec3(2.3f, 1.3f, 7.2f)));
    CHECK(segment_blocked(s, Vec3(1.0f, 1.0f, 1.0f), Vec3(1.0f, 1.0f, -1.0f)));
    CHECK(segment_blocked(s, Vec3(1.0f, 1.0f, 1.0f), Vec3(1.0f, 5.0f, 1.0f)));
    CHECK(segment_blocked(s, Vec3(10.0f, 1.0f, 7.0f), Vec3(13.0f, 1.0f, 7.0f)));
    CHECK(segment_blocked(s, Vec3(6.0f, 0.5f, 7.0f), Vec3(6.0f, -0.5f, 7.0f)));

    // The ground-truth fixtures: 10 lights, 0.3 m under the ceiling, inside a room, each seeing
    // its room's centre, every room lit, the living room by three.
    std::ifstream f(std::string(ILP_SOURCE_DIR) + "/demo/apartment-ground-truth.json");
    const auto gt = nlohmann::json::parse(f);
    REQUIRE(gt.at("type") == "ground_truth");
    REQUIRE(gt.at("lights").size() == 10);
    const std::map<std::string, std::array<float, 4>> rooms = {
        {"living", {0.10f, 7.45f, 0.10f, 4.25f}},  {"kitchen", {7.55f, 11.90f, 0.10f, 4.25f}},
        {"corridor", {0.10f, 11.90f, 4.35f, 5.45f}}, {"bedroom", {0.10f, 4.45f, 5.55f, 8.90f}},
        {"study", {4.55f, 8.45f, 5.55f, 8.90f}},   {"bath", {8.55f, 11.90f, 5.55f, 8.90f}}};
    std::map<std::string, int> lit;
    for (const auto& light : gt.at("lights")) {
        const Vec3 p(light["position"][0].get<float>(), light["position"][1].get<float>(), light["position"][2].get<float>());
        CHECK(p.y == doctest::Approx(2.3f));
        std::string room;
        for (const auto& [name, b] : rooms)
            if (p.x > b[0] && p.x < b[1] && p.z > b[2] && p.z < b[3]) room = name;
        CAPTURE(p.x);
        CAPTURE(p.z);
        REQUIRE_FALSE(room.empty());
        ++lit[room];
        const auto& b = rooms.at(room);
        // The light sees its room's centre (1 m up, above bed and bathtub): not inside a box.
        CHECK_FALSE(segment_blocked(s, p, Vec3((b[0] + b[1]) / 2, 1.0f, (b[2] + b[3]) / 2)));
    }
    CHECK(lit.size() == 6);
    CHECK(lit["living"] == 3);
}

namespace {

// The counts a shared scene's README states: the bold total and the `triangles` column of the
// "Materials" and "Groups" tables.
struct ReadmeCounts {
    size_t total = 0;
    std::map<std::string, size_t> materials, groups;
};

size_t parse_count(std::string s) {
    std::string digits;
    for (char c : s)
        if (c >= '0' && c <= '9') digits += c;
    return digits.empty() ? 0 : std::stoul(digits);
}

std::vector<std::string> cells(const std::string& line) {
    std::vector<std::string> out;
    std::stringstream ss(line.substr(1));
    std::string cell;
    while (std::getline(ss, cell, '|')) {
        size_t a = cell.find_first_not_of(' '), b = cell.find_last_not_of(' ');
        out.push_back(a == std::string::npos ? "" : cell.substr(a, b - a + 1));
    }
    return out;
}

ReadmeCounts read_readme(const fs::path& readme) {
    ReadmeCounts rc;
    std::ifstream f(readme);
    std::string line;
    std::map<std::string, size_t>* table = nullptr;
    int column = -1;
    while (std::getline(f, line)) {
        if (line.find("**Triangles**") != std::string::npos) {
            size_t end = line.rfind("**");
            size_t start = line.rfind("**", end - 1);
            rc.total = parse_count(line.substr(start + 2, end - start - 2));
        }
        if (line.rfind("## ", 0) == 0) {
            table = line.rfind("## Materials", 0) == 0 ? &rc.materials : line.rfind("## Groups", 0) == 0 ? &rc.groups : nullptr;
            column = -1;
            continue;
        }
        if (!table || line.empty() || line[0] != '|' || line.rfind("|---", 0) == 0) continue;
        auto c = cells(line);
        if (column < 0) {
            for (size_t i = 0; i < c.size(); ++i)
                if (c[i] == "triangles") column = static_cast<int>(i);
            continue;
        }
        if (c.empty() || c[0].size() < 2 || c[0].front() != '`' || static_cast<int>(c.size()) <= column) continue;
        (*table)[c[0].substr(1, c[0].size() - 2)] = parse_count(c[column]);
    }
    return rc;
}

}  // namespace

TEST_CASE("scene: shared scenes load with the triangle counts their READMEs state") {
    const fs::path root(ILP_SHARED_SCENES);
    if (!fs::is_directory(root)) {
        MESSAGE("shared scenes not found at " << root.string() << ": skipping the real-scene checks");
        return;
    }
    int scenes = 0;
    for (const auto& entry : fs::directory_iterator(root)) {
        if (!entry.is_directory() || !fs::exists(entry.path() / "README.md")) continue;
        fs::path obj;
        for (const auto& f : fs::directory_iterator(entry.path()))
            if (f.path().extension() == ".obj") obj = f.path();
        if (obj.empty()) continue;
        const std::string name = entry.path().filename().string();
        CAPTURE(name);
        ReadmeCounts rc = read_readme(entry.path() / "README.md");
        REQUIRE(rc.total > 0);
        REQUIRE_FALSE(rc.materials.empty());
        REQUIRE_FALSE(rc.groups.empty());
        auto t0 = std::chrono::steady_clock::now();
        Scene s = Scene::load(obj.string());
        double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        MESSAGE(name << ": " << s.triangle_count() << " triangles, " << s.materials().size() << " materials, "
                     << s.groups().size() << " groups, loaded in " << seconds << " s");
        CHECK(s.triangle_count() == rc.total);
        // Every usemtl and g the README lists, with its count, and nothing else.
        CHECK(count_by_material(s) == rc.materials);
        CHECK(count_by_group(s) == rc.groups);
        ++scenes;
    }
    CHECK(scenes >= 1);
}
