// Scene::load of an OBJ (+ MTL): the input is an OBJ file, optionally followed by a line
// "#MTL" and the text of the material library it then references. Loading must give a valid
// scene or an ilp::Error; any other exception, crash or sanitizer report is a bug.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>

#include "fuzz_input_file.hpp"
#include "ilp/error.hpp"
#include "ilp/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    std::string text(reinterpret_cast<const char*>(data), size);
    const std::string sep = "\n#MTL\n";
    const size_t at = text.find(sep);
    if (at != std::string::npos) {
        const std::string mtl = text.substr(at + sep.size());
        ilp::fuzz::write_input("fuzz.mtl", reinterpret_cast<const uint8_t*>(mtl.data()), mtl.size());
        text = "mtllib fuzz.mtl\n" + text.substr(0, at);
    }
    const std::string path = ilp::fuzz::write_input("fuzz.obj", reinterpret_cast<const uint8_t*>(text.data()), text.size());
    try {
        const ilp::Scene s = ilp::Scene::load(path);
        if (s.triangle_count() == 0) std::abort();
        for (size_t t = 0; t < s.triangle_count(); ++t) {
            const auto& tri = s.triangles()[t];
            for (uint32_t v : tri.v)
                if (v >= s.positions().size()) std::abort();
            if (tri.material >= s.materials().size() || tri.group >= s.groups().size()) std::abort();
            if (!std::isfinite(s.triangle_area(t))) std::abort();
        }
        for (const auto& m : s.materials())
            for (int c = 0; c < 3; ++c)
                if (!(m.albedo[c] >= 0 && m.albedo[c] <= 1)) std::abort();
        if (s.has_vertex_colors() && s.vertex_colors().size() != s.positions().size()) std::abort();
    } catch (const ilp::Error&) {
    }
    return 0;
}
