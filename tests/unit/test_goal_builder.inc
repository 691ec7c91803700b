// The in-memory scene builder shared by the goal/sensor/candidate tests (textually included, so
// each test file sees the same definition; the functions are inline).
#pragma once
#include <string>
#include <vector>

#include "ilp/scene.hpp"

namespace ilp_test_goal {

using ilp::Vec3;

struct Builder {
    std::vector<Vec3> p;
    std::vector<ilp::Triangle> t;
    std::vector<ilp::Material> materials;
    std::vector<std::string> groups;
    std::vector<ilp::Rgb> colors;

    inline uint32_t material(const std::string& name) {
        for (size_t i = 0; i < materials.size(); ++i)
            if (materials[i].name == name) return uint32_t(i);
        materials.push_back({name, ilp::Rgb(0.5f)});
        return uint32_t(materials.size() - 1);
    }
    uint32_t group(const std::string& name) {
        for (size_t i = 0; i < groups.size(); ++i)
            if (groups[i] == name) return uint32_t(i);
        groups.push_back(name);
        return uint32_t(groups.size() - 1);
    }
    // Quad a b c d (counter-clockwise seen from the side its normal points to).
    void quad(Vec3 a, Vec3 b, Vec3 c, Vec3 d, const std::string& mat, const std::string& grp, bool flip = false) {
        uint32_t base = uint32_t(p.size());
        p.insert(p.end(), {a, b, c, d});
        uint32_t m = material(mat), g = group(grp);
        if (!flip) {
            t.push_back({{base, base + 1, base + 2}, m, g});
            t.push_back({{base, base + 2, base + 3}, m, g});
        } else {
            t.push_back({{base, base + 2, base + 1}, m, g});
            t.push_back({{base, base + 3, base + 2}, m, g});
        }
    }
    // An axis-aligned box; `inward` normals for a room, outward for a solid. Faces: floor
    // (y = lo), ceiling (y = hi), four walls; `flip_floor` reverses the floor's winding only.
    void box(Vec3 lo, Vec3 hi, bool inward, const std::string& prefix, bool flip_floor = false,
             const std::string& floor_mat = "floor", const std::string& ceil_mat = "ceiling",
             const std::string& wall_mat = "wall") {
        Vec3 c[8];
        for (int i = 0; i < 8; ++i) c[i] = {(i & 1) ? hi.x : lo.x, (i & 2) ? hi.y : lo.y, (i & 4) ? hi.z : lo.z};
        bool f = !inward;  // the quads below are written with inward normals
        // floor y=lo: normal +y: (0,4,5,1) is CCW seen from above
        quad(c[0], c[4], c[5], c[1], floor_mat, "floor_" + prefix, f != flip_floor);
        quad(c[2], c[3], c[7], c[6], ceil_mat, "ceiling_" + prefix, f);   // normal -y
        quad(c[0], c[1], c[3], c[2], wall_mat, "walls_" + prefix, f);     // z=lo, normal +z
        quad(c[4], c[6], c[7], c[5], wall_mat, "walls_" + prefix, f);     // z=hi, normal -z
        quad(c[0], c[2], c[6], c[4], wall_mat, "walls_" + prefix, f);     // x=lo, normal +x
        quad(c[1], c[5], c[7], c[3], wall_mat, "walls_" + prefix, f);     // x=hi, normal -x
    }
    ilp::Scene scene(const std::string& source = "test-scene.obj") const {
        return ilp::Scene::from_triangles(p, t, materials, groups, colors, ilp::UpAxis::Y, source);
    }
};

ilp::Scene box_room(bool flip_floor, bool with_cube);

}  // namespace ilp_test_goal
