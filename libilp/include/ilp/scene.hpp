// The scene: triangles with per-triangle material and group names, albedo and optional
// per-vertex colours (the carrier of a painted goal). Coordinates stay in the file's frame
// (times `scale`); `up()` says which way is up so nothing downstream assumes +Y.
#pragma once
#include "ilp/export.hpp"
#include <cstdint>
#include <string>
#include <vector>

#include "ilp/math.hpp"

namespace ilp {

enum class UpAxis { X, Y, Z, NegX, NegY, NegZ };

struct SceneOptions {
    float scale = 1.0f;       // multiplies every coordinate (e.g. 0.01 for centimetres)
    UpAxis up = UpAxis::Y;    // which file axis points up
};

struct Material {
    std::string name;
    Rgb albedo{0.8f, 0.8f, 0.8f};  // Lambertian reflectance (MTL Kd)
};

struct Triangle {
    uint32_t v[3];           // indices into Scene::positions()
    uint32_t material = 0;   // index into Scene::materials()
    uint32_t group = 0;      // index into Scene::groups() (OBJ g / o name, "default" otherwise)
};

class ILP_API Scene {
public:
    Scene() = default;

    // Loads OBJ (+MTL), PLY, OFF or STL, chosen by extension. Throws ilp::Error naming the file
    // (and line where known) on a missing/unreadable file, no triangles, or non-finite coordinates.
    static Scene load(const std::string& path, const SceneOptions& options = {});

    // Builds a scene from memory (generators, tests, host applications). Validates like load().
    static Scene from_triangles(std::vector<Vec3> positions, std::vector<Triangle> triangles,
                                std::vector<Material> materials, std::vector<std::string> groups,
                                std::vector<Rgb> vertex_colors = {}, UpAxis up = UpAxis::Y,
                                std::string source = "<memory>");

    const std::vector<Vec3>& positions() const { return positions_; }
    const std::vector<Triangle>& triangles() const { return triangles_; }
    const std::vector<Material>& materials() const { return materials_; }
    const std::vector<std::string>& groups() const { return groups_; }
    // One colour per position, or empty when the file has none.
    const std::vector<Rgb>& vertex_colors() const { return vertex_colors_; }
    bool has_vertex_colors() const { return !vertex_colors_.empty(); }

    Vec3 up() const { return up_; }          // unit vector, in scene coordinates
    const Bounds& bounds() const { return bounds_; }
    const std::string& source() const { return source_; }  // file it came from
    // Every file load() read: the scene file, then (OBJ) each material library. Outputs must
    // never replace any of them. Empty for from_triangles().
    const std::vector<std::string>& input_files() const { return input_files_; }

    size_t triangle_count() const { return triangles_.size(); }
    Vec3 triangle_normal(size_t t) const;    // unit geometric normal (winding-dependent)
    float triangle_area(size_t t) const;
    Rgb albedo(size_t t) const { return materials_[triangles_[t].material].albedo; }

    // Index of a material / group by exact name, or -1.
    int find_material(const std::string& name) const;
    int find_group(const std::string& name) const;

private:
    void finalize();  // validates, computes bounds

    std::vector<Vec3> positions_;
    std::vector<Triangle> triangles_;
    std::vector<Material> materials_;
    std::vector<std::string> groups_;
    std::vector<Rgb> vertex_colors_;
    Vec3 up_{0, 1, 0};
    Bounds bounds_;
    std::string source_;
    std::vector<std::string> input_files_;
};

ILP_API Vec3 up_vector(UpAxis axis);
ILP_API UpAxis parse_up_axis(const std::string& text);  // "x", "y", "z", "-x", "+y", ...

}  // namespace ilp
