// Scene::load of a PLY through OpenMesh, the path that carries per-vertex (and per-face)
// colours for painted goals: a valid scene with colours in [0, 1], or an ilp::Error.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

#include "fuzz_input_file.hpp"
#include "ilp/error.hpp"
#include "ilp/scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    const std::string path = ilp::fuzz::write_input("fuzz.ply", data, size);
    try {
        const ilp::Scene s = ilp::Scene::load(path);
        for (const auto& tri : s.triangles())
            for (uint32_t v : tri.v)
                if (v >= s.positions().size()) std::abort();
        for (const auto& p : s.positions())
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) std::abort();
        if (s.has_vertex_colors()) {
            if (s.vertex_colors().size() != s.positions().size()) std::abort();
            for (const auto& c : s.vertex_colors())
                for (int k = 0; k < 3; ++k)
                    if (!(c[k] >= 0 && c[k] <= 1)) std::abort();
        }
    } catch (const ilp::Error&) {
    }
    return 0;
}
