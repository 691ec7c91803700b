// Scene::load: picks a reader by extension, then hands everything to from_triangles so that
// the invariants are checked in exactly one place whatever the format.
#include <cctype>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>

#include "ilp/error.hpp"
#include "ilp/scene.hpp"
#include "scene/file_text.hpp"
#include "scene/mesh_data.hpp"

namespace ilp {

namespace scene {
void warn(const std::string& text) { std::cerr << "warning: " << text << '\n'; }
}  // namespace scene

Scene Scene::load(const std::string& path, const SceneOptions& options) {
    if (!(std::isfinite(options.scale) && options.scale > 0.0f))
        throw Error(path, 0, "scene scale must be a positive finite number, got " + std::to_string(options.scale));
    std::string ext = std::filesystem::path(path).extension().string();
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    const bool is_obj = ext == ".obj";
    const bool is_om = ext == ".ply" || ext == ".off" || ext == ".stl";
    if (!is_obj && !is_om)
        throw Error(path, 0, "unknown scene format '" + ext + "' (supported: .obj, .ply, .off, .stl)");
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw Error(path, 0, "no such file");
    if (!ilp::scene::is_readable_file(path)) throw Error(path, 0, "not a readable file");

    ilp::scene::MeshData m = is_obj ? ilp::scene::read_obj(path, options.scale) : ilp::scene::read_openmesh(path, options.scale);
    Scene scene = from_triangles(std::move(m.positions), std::move(m.triangles), std::move(m.materials),
                                 std::move(m.groups), std::move(m.vertex_colors), options.up, path);
    scene.input_files_.push_back(path);
    for (auto& f : m.other_files) scene.input_files_.push_back(std::move(f));
    return scene;
}

}  // namespace ilp
