// What a file reader hands to Scene::load: the raw pieces of a scene before validation.
// Readers fill this; Scene::from_triangles checks every invariant in one place.
#pragma once
#include <string>
#include <vector>

#include "ilp/scene.hpp"

namespace ilp::scene {

struct MeshData {
    std::vector<Vec3> positions;
    std::vector<Triangle> triangles;
    std::vector<Material> materials;
    std::vector<std::string> groups;
    std::vector<Rgb> vertex_colors;  // empty, or one per position
    std::vector<std::string> other_files;  // files read besides the scene file (MTL libraries)
};

// Wavefront OBJ (+ MTL). Own parser: OpenMesh drops usemtl/g/o names and, read into a
// TriMesh, loses or duplicates triangles at non-manifold edges.
MeshData read_obj(const std::string& path, float scale);

// PLY (ascii/binary), OFF and STL through OpenMesh (PolyMesh, then a fan per polygon).
MeshData read_openmesh(const std::string& path, float scale);

// Prints "warning: <text>" on stderr. One place, so a host could later redirect it.
void warn(const std::string& text);

}  // namespace ilp::scene
