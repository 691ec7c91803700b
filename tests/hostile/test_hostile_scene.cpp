// Hostile scene files: truncated and garbage OBJ / MTL / PLY, out-of-range indices, non-finite
// and enormous coordinates, empty scenes. Every one is an ilp::Error whose message starts with
// the file (and line where the format has lines), or — for degenerate triangles — documented,
// accepted behaviour. docs/bad-inputs.md lists each case with the message asserted here.
#include <doctest/doctest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "hostile/hostile_support.hpp"
#include "ilp/candidates.hpp"
#include "ilp/goal.hpp"
#include "ilp/scene.hpp"
#include "ilp/sensor.hpp"

using ilp::Scene;
using namespace ilp::hostile;

namespace {

const char* kTri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";

std::string scene_load_error(const std::string& path, const ilp::SceneOptions& o = {}) {
    return hostile_error([&] { Scene::load(path, o); });
}

std::string ply_header(const char* format, int vertices, int faces, bool colour) {
    std::string h = std::string("ply\nformat ") + format + " 1.0\nelement vertex " + std::to_string(vertices) +
                    "\nproperty float x\nproperty float y\nproperty float z\n";
    if (colour) h += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    return h + "element face " + std::to_string(faces) + "\nproperty list uchar int vertex_indices\nend_header\n";
}

template <typename T>
void put(std::string& s, T v) {
    s.append(reinterpret_cast<const char*>(&v), sizeof v);
}

}  // namespace

TEST_CASE("hostile: truncated OBJ files name the file and the line where they stop") {
    TempDir d;
    // Cut inside a face, inside a vertex, and inside an index token.
    std::string e = scene_load_error(d.write("cut_face.obj", std::string(kTri) + "f 1 2"));
    CHECK(has(e, "cut_face.obj:4: a face needs at least 3 vertices, got 2"));
    e = scene_load_error(d.write("cut_vertex.obj", "v 0 0 0\nv 1 0 0\nv 0 1"));
    CHECK(has(e, "cut_vertex.obj:3: a vertex needs x y z [w] or x y z r g b, got 2 numbers"));
    // "3/" is a legal shape (v/ with an empty vt); a lone "/" is not.
    CHECK_NOTHROW(Scene::load(d.write("cut_slash.obj", std::string(kTri) + "f 1/ 2/ 3/")));
    e = scene_load_error(d.write("cut_token.obj", std::string(kTri) + "f 1 2 /"));
    CHECK(has(e, "cut_token.obj:4: bad face vertex '/'"));
    // A file that ends before any face: the loader says there is nothing to light.
    e = scene_load_error(d.write("only_vertices.obj", kTri));
    CHECK(has(e, "only_vertices.obj: no faces: the file has no triangles"));
}

TEST_CASE("hostile: garbage OBJ bytes are refused with the line, never read as geometry") {
    TempDir d;
    std::string bin = std::string(kTri) + "f 1 2 3\n" + std::string("\x7f" "ELF\x02\x01\x01\0\0\0", 10) + "\n";
    CHECK(has(scene_load_error(d.write("binary.obj", bin)), "binary.obj:5: binary data in a text OBJ file"));
    CHECK(has(scene_load_error(d.write("symbols.obj", std::string(kTri) + "f 1 2 3\n@@@ 1 2 3\n")),
              "symbols.obj:5: not an OBJ statement: '@@@'"));
    CHECK(has(scene_load_error(d.write("number.obj", std::string(kTri) + "f 1 2 3\nv 1 2 3q\n")),
              "number.obj:5: '3q' is not a number"));
    // An index too large for any integer type is a bad token, not a wrapped index.
    CHECK(has(scene_load_error(d.write("bigint.obj", std::string(kTri) + "f 1 2 99999999999999999999999\n")),
              "bigint.obj:4: bad face vertex '99999999999999999999999'"));
}

TEST_CASE("hostile: OBJ indices out of range, absolute, relative and beyond 32 bits") {
    TempDir d;
    CHECK(has(scene_load_error(d.write("abs.obj", std::string(kTri) + "f 1 2 4\n")),
              "abs.obj:4: vertex index 4 out of range (the file has 3 vertices)"));
    CHECK(has(scene_load_error(d.write("rel.obj", std::string(kTri) + "f -1 -2 -4\n")),
              "rel.obj:4: relative vertex index -4 reaches before the first vertex (3 defined so far)"));
    // Relative indices count back from the face's own line, not from the end of the file.
    CHECK(has(scene_load_error(d.write("rel_early.obj", "v 0 0 0\nf -1 -2 -3\nv 1 0 0\nv 0 1 0\n")),
              "rel_early.obj:2: relative vertex index -2 reaches before the first vertex (1 defined so far)"));
    CHECK(has(scene_load_error(d.write("wide.obj", std::string(kTri) + "f 1 2 4294967297\n")),
              "wide.obj:4: vertex index 4294967297 out of range"));
    CHECK(has(scene_load_error(d.write("negwide.obj", std::string(kTri) + "f 1 2 -4294967297\n")),
              "negwide.obj:4: relative vertex index -4294967297 reaches before the first vertex"));
    // In range, relative: fine.
    CHECK(Scene::load(d.write("relok.obj", std::string(kTri) + "f -3 -2 -1\n")).triangle_count() == 1);
}

TEST_CASE("hostile: degenerate and zero-area triangles are kept, sampled never, named when alone") {
    TempDir d;
    // Repeated index, collinear corners, and one real triangle (documented in obj_reader.cpp:
    // triangle indices stay equal to the file's).
    Scene s = Scene::load(d.write("degen.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 0 1\n"
                                              "g line\nf 1 1 2\nf 1 2 3\n"
                                              "g real\nf 1 4 2\n"));
    REQUIRE(s.triangle_count() == 3);
    CHECK(s.triangle_area(0) == 0.0f);
    CHECK(s.triangle_area(1) == 0.0f);
    CHECK(s.triangle_area(2) == doctest::Approx(0.5f));
    CHECK(s.triangle_normal(0) == ilp::Vec3(0, 0, 0));  // faces nowhere, never NaN
    CHECK(s.triangle_normal(1) == ilp::Vec3(0, 0, 0));

    ilp::Goal all = ilp::Goal::parse(R"({"sensors": 64, "regions": [{"target": 1, "side": "front"}]})", "all.json");
    ilp::SensorSet sensors = ilp::sample_sensors(s, all);
    REQUIRE(sensors.size() == 64);
    for (const auto& x : sensors) CHECK(x.triangle == 2u);

    ilp::Goal line = ilp::Goal::parse(R"({"regions": [{"group": "line", "target": 1, "side": "front"}]})", "line.json");
    CHECK(has(hostile_error([&] { ilp::sample_sensors(s, line); }),
              "line.json: regions[0] selects only zero-area triangles"));
    // A region whose only triangles are degenerate, selected by facing: they face nowhere.
    ilp::Goal up = ilp::Goal::parse(R"({"regions": [{"group": "line", "facing": "up", "target": 1}]})", "up.json");
    CHECK(has(hostile_error([&] { ilp::sample_sensors(s, up); }), "up.json: regions[0] selects no triangles of"));
}

TEST_CASE("hostile: NaN and infinite coordinates in every format name the file and vertex") {
    TempDir d;
    CHECK(has(scene_load_error(d.write("nan.obj", "v 0 0 0\nv 1 0 0\nv 0 -nan 0\nf 1 2 3\n")),
              "nan.obj:3: non-finite vertex value '-nan'"));
    CHECK(has(scene_load_error(d.write("inf.obj", "v 0 0 0\nv 1 0 0\nv 0 1 +inf\nf 1 2 3\n")),
              "inf.obj:3: non-finite vertex value '+inf'"));
    // Finite in the file, infinite after --scale.
    ilp::SceneOptions big;
    big.scale = 1e30f;
    CHECK(has(scene_load_error(d.write("scaled.obj", "v 0 0 0\nv 1e10 0 0\nv 0 1 0\nf 1 2 3\n"), big),
              "scaled.obj:2: vertex overflows after scaling"));
    // A float overflow in the text is read as infinity by from_chars? No: it is out of range.
    CHECK(has(scene_load_error(d.write("overflow.obj", "v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n")),
              "overflow.obj:2: '1e39' is not a number"));

    std::string ply = ply_header("binary_little_endian", 3, 1, true);
    const float xs[3][3] = {{0, 0, 0}, {1, 0, 0}, {0, std::numeric_limits<float>::quiet_NaN(), 0}};
    for (const auto& v : xs) {
        for (float c : v) put(ply, c);
        for (int k = 0; k < 3; ++k) put(ply, uint8_t(200));
    }
    put(ply, uint8_t(3));
    for (int32_t i : {0, 1, 2}) put(ply, i);
    CHECK(has(scene_load_error(d.write("nan.ply", ply)), "nan.ply: vertex 3 has a non-finite coordinate"));

    std::string stl(80, ' ');
    put(stl, uint32_t(1));
    const float tri[12] = {0, 0, 1, 0, 0, 0, 1, 0, 0, 0, std::numeric_limits<float>::infinity(), 0};
    for (float f : tri) put(stl, f);
    put(stl, uint16_t(0));
    CHECK(has(scene_load_error(d.write("inf.stl", stl)), "inf.stl: vertex"));
    CHECK(has(scene_load_error(d.write("inf.stl", stl)), "has a non-finite coordinate"));
}

TEST_CASE("hostile: empty scenes: no bytes, only comments, faces with no file, nothing in memory") {
    TempDir d;
    CHECK(has(scene_load_error(d.write("empty.obj", "")), "empty.obj: no faces: the file has no triangles"));
    CHECK(has(scene_load_error(d.write("comments.obj", "# nothing\n\n   \n# here\n")),
              "comments.obj: no faces: the file has no triangles"));
    CHECK(has(scene_load_error(d.write("zero.ply", ply_header("ascii", 0, 0, false))), "zero.ply: no faces"));
    CHECK(has(scene_load_error(d.write("empty.ply", "")), "empty.ply:1: not a PLY file (no 'ply' magic line)"));
    CHECK(has(scene_load_error(d.write("empty.off", "")), "empty.off:1: not an OFF file"));
    CHECK(has(scene_load_error(d.write("empty.stl", "")), "empty.stl: not an STL file (too short for a binary STL)"));
    CHECK(has(hostile_error([] { Scene::from_triangles({}, {}, {}, {}, {}, ilp::UpAxis::Y, "mem"); }),
              "mem: the scene has no triangles"));
}

TEST_CASE("hostile: truncated and garbage MTL files name the MTL and its line") {
    TempDir d;
    const std::string obj = "mtllib m.mtl\n" + std::string(kTri) + "usemtl a\nf 1 2 3\n";
    auto with_mtl = [&](const std::string& mtl) {
        d.write("m.mtl", mtl);
        return scene_load_error(d.write("uses.obj", obj));
    };
    CHECK(has(with_mtl("newmtl a\nKd 0.5 0.5"), "m.mtl:2: Kd needs 1 or 3 numbers, got 2"));
    CHECK(has(with_mtl("newmtl a\nKd"), "m.mtl:2: Kd without a value"));
    CHECK(has(with_mtl("newmtl"), "m.mtl:1: newmtl without a name"));
    CHECK(has(with_mtl("newmtl a\nKd 0.5 nan 0.5\n"), "m.mtl:2: Kd: non-finite value"));
    CHECK(has(with_mtl("newmtl a\nKd 1 2 3 4\n"), "m.mtl:2: Kd takes at most 3 numbers"));
    CHECK(has(with_mtl(std::string("newmtl a\n\0\x01\x02garbage", 20)), "m.mtl:2: binary data in a text MTL file"));
    // An MTL that is a folder is not silently skipped as "missing": it cannot be read at all,
    // so the loader warns and keeps the 0.8 default (documented degrade, like a missing MTL).
    fs::create_directories(d.file("dir.mtl"));
    Scene s = Scene::load(d.write("dir.obj", "mtllib dir.mtl\n" + std::string(kTri) + "usemtl a\nf 1 2 3\n"));
    CHECK(s.albedo(0).r == doctest::Approx(0.8f));
}

TEST_CASE("hostile: truncated, out-of-range and garbage PLY files are refused, not read short") {
    TempDir d;
    // Binary data cut after two of three vertices.
    std::string cut = ply_header("binary_little_endian", 3, 1, true);
    for (int v = 0; v < 2; ++v) {
        for (int k = 0; k < 3; ++k) put(cut, float(v));
        for (int k = 0; k < 3; ++k) put(cut, uint8_t(255));
    }
    CHECK(has(scene_load_error(d.write("cut.ply", cut)), "cut.ply: PLY data ends inside element 'vertex' 3 of 3 (truncated file)"));
    // A header with no end.
    CHECK(has(scene_load_error(d.write("noend.ply", "ply\nformat ascii 1.0\nelement vertex 3\n")),
              "noend.ply: PLY header has no end_header"));
    CHECK(has(scene_load_error(d.write("badcount.ply", "ply\nformat ascii 1.0\nelement vertex -3\nend_header\n")),
              "badcount.ply:3: bad element count '-3'"));
    CHECK(has(scene_load_error(d.write("format.ply", "ply\nformat utf8 1.0\nelement vertex 0\nend_header\n")),
              "format.ply:2: unknown PLY format 'utf8'"));

    // One good face and one that points past the vertices: OpenMesh would drop the bad one with a
    // line on stderr; the loader refuses the file instead of lighting a scene with a hole.
    const std::string verts = "0 0 0 255 0 0\n1 0 0 255 0 0\n0 1 0 255 0 0\n";
    std::string e = scene_load_error(d.write("range.ply", ply_header("ascii", 3, 2, true) + verts + "3 0 1 2\n3 0 1 7\n"));
    CHECK(has(e, "range.ply: 1 of 2 faces could not be read: a vertex index outside 0..2"));
    e = scene_load_error(d.write("negative.ply", ply_header("ascii", 3, 2, true) + verts + "3 0 1 2\n3 0 1 -1\n"));
    CHECK(has(e, "negative.ply: 1 of 2 faces could not be read"));
    e = scene_load_error(d.write("colour.ply", ply_header("ascii", 3, 1, true) +
                                             "0 0 0 255 0 0\n1 0 0 red 0 0\n0 1 0 255 0 0\n3 0 1 2\n"));
    CHECK(has(e, "colour.ply:"));
    CHECK(!has(e, "<non-ilp exception>"));
    // Found by fuzz/fuzz_ply: a face list OpenMesh cannot use plus face colours made its importer
    // write the colour of the refused face at index -1, before the colour array (heap
    // corruption; visible under scripts/sanitize.sh). Now an error, and no write.
    const std::string face_colour =
        "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
        "element face 2\nproperty list uchar int vertex_indreds\nproperty uchar red\nproperty uchar green\n"
        "property uchar blue\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n3 0 1 2 255 0 0\n3 0 2 3 0 255 0\n";
    CHECK(has(scene_load_error(d.write("fcolour.ply", face_colour)), "fcolour.ply:"));
    e = scene_load_error(d.write("fcolour_range.ply",
                           "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                           "element face 2\nproperty list uchar int vertex_indices\nproperty uchar red\nproperty uchar green\n"
                           "property uchar blue\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2 9 9 9\n3 0 1 9 255 0 0\n"));
    CHECK(has(e, "fcolour_range.ply: 1 of 2 faces could not be read"));
    // Found by fuzz/fuzz_ply: OpenMesh trusts list counts, and a negative one ("3-3" read as a
    // count, or 0xFFFFFFFF in a binary int count) made it push vertex handles until memory ran
    // out. The body is walked against the header first.
    const std::string four = "0 0 0 255 0 0\n1 0 0 0 255 0\n1 0 1 0 0 255\n0 0 1 255 255 255\n";
    CHECK(has(scene_load_error(d.write("dash.ply", ply_header("ascii", 4, 2, true) + four + "4 0 1 2 3-3 1 4 2\n3 0 1 2\n")),
              "dash.ply:17: PLY value '3-3' in element 'face' 1 of 2 is not a number"));
    CHECK(has(scene_load_error(d.write("negcount.ply", ply_header("ascii", 4, 1, true) + four + "-3 0 1 2\n")),
              "negcount.ply:17: PLY list count '-3' in element 'face' 1 of 1 is not a count that fits in the file"));
    CHECK(has(scene_load_error(d.write("short.ply", ply_header("ascii", 4, 2, true) + four + "3 0 1 2\n3 0 1\n")),
              "short.ply:18: PLY data ends inside element 'face' 2 of 2 (truncated file)"));
    std::string huge = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                       "property float z\nelement face 1\nproperty list int int vertex_indices\nend_header\n";
    for (int k = 0; k < 9; ++k) put(huge, float(k % 2));
    put(huge, int32_t(-1));
    for (int32_t i : {0, 1, 2}) put(huge, i);
    CHECK(has(scene_load_error(d.write("hugecount.ply", huge)),
              "hugecount.ply: PLY list count -1 in element 'face' 1 of 1 does not fit in the file"));
    // A well-formed binary file with an int count still loads.
    std::string fine = huge.substr(0, huge.size() - 16);
    put(fine, int32_t(3));
    for (int32_t i : {0, 1, 2}) put(fine, i);
    CHECK(Scene::load(d.write("fine.ply", fine)).triangle_count() == 1);
    // Also found by fuzz/fuzz_ply: OpenMesh's header parser wrote out of bounds (SEGV) on a
    // header line it did not expect. Every header line is now checked first.
    std::string garbled = "ply\nformat binary_big_endian 1.0\neleme\xff\xff\xffnt vertex 4\nproperty float x\nend_header\n";
    CHECK(has(scene_load_error(d.write("garbled.ply", garbled)), "garbled.ply:3: PLY header holds a non-text byte"));
    CHECK(has(scene_load_error(d.write("words.ply", "ply\nformat ascii 1.0\nelemnt vertex 3\nend_header\n")),
              "words.ply:3: PLY header: unknown line 'elemnt'"));
    CHECK(has(scene_load_error(d.write("ptype.ply", "ply\nformat ascii 1.0\nelement vertex 0\nproperty flot x\nend_header\n")),
              "ptype.ply:4: PLY header: unknown property type 'flot'"));
    CHECK(has(scene_load_error(d.write("orphan.ply", "ply\nformat ascii 1.0\nproperty float x\nend_header\n")),
              "orphan.ply:3: PLY header: a property before any element"));
    // And a hang (fuzz_ply): "end_header" followed by a byte other than a line end.
    CHECK(has(scene_load_error(d.write("endhdr.ply", ply_header("ascii", 3, 1, false).substr(0, 143) + "end_header\xd2" "0 0 0\n")),
              "endhdr.ply: PLY header: end_header must be a line of its own"));
    CHECK(has(scene_load_error(d.write("version.ply", "ply\nformat ascii '1.0\nelement vertex 0\nend_header\n")),
              "version.ply:2: PLY header: the format version ''1.0' is not a number (expected 1.0)"));
    // The same faces in OFF: counted against the header too.
    e = scene_load_error(d.write("range.off", "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 9\n"));
    CHECK(has(e, "range.off: 1 of 2 faces could not be read"));
    // OFF's face sizes, like PLY's list counts: OpenMesh allocated until out of memory on a
    // negative one. Walked first; comments are no data.
    const std::string off = "OFF\n4 2 0\n0 0 0\n1 0 0 # a comment\n1 0 1\n0 0 1\n3 0 1 2\n";
    CHECK(has(scene_load_error(d.write("neg.off", off + "-3 0 2 3\n")),
              "neg.off:8: OFF face 2 of 2: the vertex count '-3' is not a non-negative integer"));
    CHECK(has(scene_load_error(d.write("dash.off", off + "3-3 0 2 3\n")),
              "dash.off:8: OFF face 2 of 2: the vertex count '3-3' is not a non-negative integer"));
    CHECK(has(scene_load_error(d.write("few.off", off + "4 0 2\n")), "few.off:8: OFF face 2 of 2: says 4 vertices but index 3 is missing"));
    CHECK(has(scene_load_error(d.write("cutoff.off", off)), "cutoff.off:7: OFF face 2 of 2: the data ends (truncated file)"));
    CHECK(has(scene_load_error(d.write("vert.off", "OFF\n3 1 0\n0 0 0\n1 x 0\n0 1 0\n3 0 1 2\n")),
              "vert.off:4: OFF vertex 2: 'x' is not a coordinate"));
    CHECK(Scene::load(d.write("good.off", off + "3 0 2 3\n")).triangle_count() == 2);
}

TEST_CASE("hostile: enormous coordinates are refused at load, before any grid or ray") {
    TempDir d;
    const std::string room_1e30 = "v -1e30 0 -1e30\nv 1e30 0 -1e30\nv 1e30 0 1e30\nv -1e30 0 1e30\nf 1 4 3 2\n";
    CHECK(has(scene_load_error(d.write("huge.obj", room_1e30)),
              "huge.obj: vertex 1 has a coordinate of magnitude 1e+30, beyond the supported 1e+18 scene units"));
    ilp::SceneOptions cm;
    cm.scale = 1e10f;
    CHECK(has(scene_load_error(d.write("scaled.obj", "v 0 0 0\nv 1e9 0 0\nv 0 1 0\nf 1 2 3\n"), cm),
              "scaled.obj: vertex 2 has a coordinate of magnitude 1e+19"));
    CHECK(has(hostile_error([] {
                  Scene::from_triangles({{0, 0, 0}, {1, 0, 0}, {0, 0, -3e20f}}, {{{0, 1, 2}, 0, 0}}, {}, {}, {},
                                        ilp::UpAxis::Y, "mem");
              }),
              "mem: vertex 3 has a coordinate of magnitude 3e+20"));
}

TEST_CASE("hostile: a huge but legal scene gives normals, areas and a refused fine grid") {
    // 2e15 units across: inside the supported range, so every float quantity must stay finite.
    const float h = 1e15f;
    Scene s = Scene::from_triangles({{-h, 0, -h}, {h, 0, -h}, {h, 0, h}, {-h, 0, h}, {-h, h, -h}, {h, h, -h}, {h, h, h}, {-h, h, h}},
                                    {{{0, 3, 2}, 0, 0}, {{0, 2, 1}, 0, 0}, {{4, 5, 6}, 0, 0}, {{4, 6, 7}, 0, 0}},
                                    {}, {}, {}, ilp::UpAxis::Y, "big");
    CHECK(s.triangle_normal(0).y == doctest::Approx(1.0f));
    CHECK(std::isfinite(s.triangle_area(0)));
    CHECK(s.triangle_area(0) == doctest::Approx(2e30f));
    ilp::Goal g = ilp::Goal::parse(R"({"sensors": 20, "regions": [{"facing": "up", "target": 1, "box":
        {"min": [-1e16, -1, -1e16], "max": [1e16, 1, 1e16]}}]})", "big.json");
    ilp::SensorSet sensors = ilp::sample_sensors(s, g);
    REQUIRE(sensors.size() == 20);
    for (const auto& x : sensors) CHECK(std::isfinite(x.position.x));

    ilp::CandidateOptions o;
    o.cell_size = 0.1f;  // 2e16 cells per axis: refused with the count, nothing allocated
    CHECK(has(hostile_error([&] { ilp::CandidateSet::build(s, sensors, o); }), "big: candidates: a cell size of 0.1 gives"));
    CHECK(has(hostile_error([&] { ilp::CandidateSet::build(s, sensors, o); }), "cells; use a larger cell_size"));
}

// A cell count per axis above 2^63 must be refused before any integer conversion (llround would
// overflow and clamp to one cell); a box beyond Embree's +-1.8e18 ray range must be refused
// before a ray is traced.
TEST_CASE("hostile: candidate grids over absurd extents are refused with the count") {
    const float h = 1e17f;
    Scene s = Scene::from_triangles({{-h, 0, -h}, {h, 0, -h}, {h, 0, h}, {-h, 0, h}},
                                    {{{0, 3, 2}, 0, 0}, {{0, 2, 1}, 0, 0}}, {}, {}, {}, ilp::UpAxis::Y, "wide");
    ilp::SensorSet sensors(1);
    sensors[0].position = {0, 0.001f, 0};
    sensors[0].normal = {0, 1, 0};
    ilp::CandidateOptions o;
    o.cell_size = 1e-3f;
    o.box = ilp::Bounds{{-h, 1, -h}, {h, 2, h}};
    CHECK(has(hostile_error([&] { ilp::CandidateSet::build(s, sensors, o); }), "wide: candidates: a cell size of 0.001 gives"));
    o.cell_size = 0;
    o.box = ilp::Bounds{{0, 0, 0}, {1e30f, 1e30f, 1e30f}};
    CHECK(has(hostile_error([&] { ilp::CandidateSet::build(s, sensors, o); }), "wide: candidates: the candidate box reaches beyond +-1e18 scene units"));
}
