// ilp._core.Scene: a scene from a file (OBJ+MTL, PLY, OFF, STL) or from numpy arrays.
#include <cmath>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.hpp"

namespace ilp::python {

using FloatArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using IndexArray = py::array_t<long long, py::array::c_style | py::array::forcecast>;

static PyScene load_scene(const std::string& path, float scale, const std::string& up) {
    if (!(scale > 0) || !std::isfinite(scale)) throw py::value_error("scale must be a positive number");
    SceneOptions o;
    o.scale = scale;
    o.up = parse_up_axis(up);
    PyScene s;
    {
        py::gil_scoped_release release;
        s.scene = std::make_shared<const Scene>(Scene::load(path, o));
    }
    s.scale = scale;
    s.up = up;
    s.path = path;
    return s;
}

static void require_rows(const py::array& a, const char* name, py::ssize_t columns) {
    if (a.ndim() != 2 || a.shape(1) != columns)
        throw py::value_error(std::string(name) + " must have shape (n, " + std::to_string(columns) + ")");
}

static std::vector<uint32_t> indices(const std::optional<IndexArray>& a, size_t count, size_t limit,
                                     const char* name, const char* of) {
    std::vector<uint32_t> out(count, 0);
    if (!a) return out;
    if (a->ndim() != 1 || size_t(a->shape(0)) != count)
        throw py::value_error(std::string(name) + " must have shape (" + std::to_string(count) + ",): one per triangle");
    auto v = a->unchecked<1>();
    for (size_t i = 0; i < count; ++i) {
        if (v(py::ssize_t(i)) < 0 || size_t(v(py::ssize_t(i))) >= limit)
            throw py::value_error(std::string(name) + "[" + std::to_string(i) + "] = " + std::to_string(v(py::ssize_t(i))) +
                                  " is not an index into the " + std::to_string(limit) + " " + of);
        out[i] = uint32_t(v(py::ssize_t(i)));
    }
    return out;
}

static PyScene scene_from_arrays(const FloatArray& vertices, const IndexArray& triangles,
                                 const std::optional<IndexArray>& material_index, const std::optional<FloatArray>& albedos,
                                 const std::optional<std::vector<std::string>>& material_names,
                                 const std::optional<IndexArray>& group_index,
                                 const std::optional<std::vector<std::string>>& group_names,
                                 const std::optional<FloatArray>& vertex_colors, const std::string& up,
                                 const std::string& name) {
    require_rows(vertices, "vertices", 3);
    require_rows(triangles, "triangles", 3);
    const size_t nv = size_t(vertices.shape(0)), nt = size_t(triangles.shape(0));
    std::vector<Vec3> positions(nv);
    auto pv = vertices.unchecked<2>();
    for (size_t i = 0; i < nv; ++i)
        positions[i] = {float(pv(py::ssize_t(i), 0)), float(pv(py::ssize_t(i), 1)), float(pv(py::ssize_t(i), 2))};

    // Materials: as many as the largest of albedos / names / index + 1 says (at least one).
    size_t nm = 1;
    if (albedos) {
        require_rows(*albedos, "albedos", 3);
        nm = size_t(albedos->shape(0));
    }
    if (material_names) {
        if (albedos && material_names->size() != nm)
            throw py::value_error("material_names has " + std::to_string(material_names->size()) + " names for " +
                                  std::to_string(nm) + " albedos");
        nm = material_names->size();
    }
    if (!albedos && !material_names && material_index && material_index->size() > 0) {
        auto v = material_index->unchecked<1>();
        long long hi = 0;
        for (py::ssize_t i = 0; i < v.shape(0); ++i) hi = std::max(hi, v(i));
        nm = size_t(hi) + 1;
    }
    if (nm == 0) throw py::value_error("a scene needs at least one material");
    std::vector<Material> materials(nm);
    for (size_t k = 0; k < nm; ++k) {
        materials[k].name = material_names ? (*material_names)[k] : (nm == 1 ? "default" : "material" + std::to_string(k));
        if (albedos) {
            auto a = albedos->unchecked<2>();
            materials[k].albedo = {float(a(py::ssize_t(k), 0)), float(a(py::ssize_t(k), 1)), float(a(py::ssize_t(k), 2))};
            for (int c = 0; c < 3; ++c)
                if (!(materials[k].albedo[c] >= 0 && materials[k].albedo[c] <= 1))
                    throw py::value_error("albedos[" + std::to_string(k) + "] must lie in [0, 1]");
        }
    }
    std::vector<std::string> groups = group_names ? *group_names : std::vector<std::string>{"default"};
    if (groups.empty()) throw py::value_error("group_names must not be empty");

    const std::vector<uint32_t> mat = indices(material_index, nt, nm, "material_index", "materials");
    const std::vector<uint32_t> grp = indices(group_index, nt, groups.size(), "group_index", "group names");
    std::vector<Triangle> tris(nt);
    auto pt = triangles.unchecked<2>();
    for (size_t t = 0; t < nt; ++t) {
        for (int k = 0; k < 3; ++k) {
            const long long v = pt(py::ssize_t(t), k);
            if (v < 0 || size_t(v) >= nv)
                throw py::value_error("triangles[" + std::to_string(t) + "] refers to vertex " + std::to_string(v) +
                                      " of " + std::to_string(nv));
            tris[t].v[k] = uint32_t(v);
        }
        tris[t].material = mat[t];
        tris[t].group = grp[t];
    }
    std::vector<Rgb> colors;
    if (vertex_colors) {
        require_rows(*vertex_colors, "vertex_colors", 3);
        if (size_t(vertex_colors->shape(0)) != nv) throw py::value_error("vertex_colors needs one row per vertex");
        auto c = vertex_colors->unchecked<2>();
        colors.resize(nv);
        for (size_t i = 0; i < nv; ++i)
            colors[i] = {float(c(py::ssize_t(i), 0)), float(c(py::ssize_t(i), 1)), float(c(py::ssize_t(i), 2))};
    }
    PyScene s;
    s.scene = std::make_shared<const Scene>(Scene::from_triangles(std::move(positions), std::move(tris), std::move(materials),
                                                                  std::move(groups), std::move(colors),
                                                                  parse_up_axis(up), name));
    s.up = up;
    return s;
}

void bind_scene(py::module_& m) {
    py::class_<PyScene>(m, "Scene", "A triangle scene with materials, groups and optional vertex colours.")
        .def_static("load", &load_scene, py::arg("path"), py::arg("scale") = 1.0f, py::arg("up") = "y",
                    "Loads OBJ (+MTL), PLY, OFF or STL; `scale` multiplies coordinates, `up` names the up axis.")
        .def_static("from_arrays", &scene_from_arrays, py::arg("vertices"), py::arg("triangles"),
                    py::arg("material_index") = py::none(), py::arg("albedos") = py::none(),
                    py::arg("material_names") = py::none(), py::arg("group_index") = py::none(),
                    py::arg("group_names") = py::none(), py::arg("vertex_colors") = py::none(), py::arg("up") = "y",
                    py::arg("name") = "<numpy>", "Builds a scene from numpy arrays (see ilp.Scene.from_arrays).")
        .def_property_readonly("triangle_count", [](const PyScene& s) { return s.scene->triangle_count(); })
        .def_property_readonly("vertex_count", [](const PyScene& s) { return s.scene->positions().size(); })
        .def_property_readonly("materials", [](const PyScene& s) {
            std::vector<std::string> r;
            for (const auto& mt : s.scene->materials()) r.push_back(mt.name);
            return r;
        })
        .def_property_readonly("groups", [](const PyScene& s) { return s.scene->groups(); })
        .def_property_readonly("has_vertex_colors", [](const PyScene& s) { return s.scene->has_vertex_colors(); })
        .def_property_readonly("source", [](const PyScene& s) { return s.scene->source(); })
        .def_property_readonly("scale", [](const PyScene& s) { return s.scale; })
        .def_property_readonly("up", [](const PyScene& s) {
            const Vec3 u = s.scene->up();
            return py::make_tuple(u.x, u.y, u.z);
        })
        .def_property_readonly("bounds", [](const PyScene& s) {
            const Bounds& b = s.scene->bounds();
            return py::make_tuple(py::make_tuple(b.lo.x, b.lo.y, b.lo.z), py::make_tuple(b.hi.x, b.hi.y, b.hi.z));
        })
        .def_property_readonly("vertices", [](const PyScene& s) {
            const auto& p = s.scene->positions();
            py::array_t<float> a({py::ssize_t(p.size()), py::ssize_t(3)});
            auto w = a.mutable_unchecked<2>();
            for (size_t i = 0; i < p.size(); ++i)
                for (int c = 0; c < 3; ++c) w(py::ssize_t(i), c) = p[i][c];
            return a;
        })
        .def_property_readonly("triangles", [](const PyScene& s) {
            const auto& t = s.scene->triangles();
            py::array_t<uint32_t> a({py::ssize_t(t.size()), py::ssize_t(3)});
            auto w = a.mutable_unchecked<2>();
            for (size_t i = 0; i < t.size(); ++i)
                for (int c = 0; c < 3; ++c) w(py::ssize_t(i), c) = t[i].v[c];
            return a;
        })
        .def("__repr__", [](const PyScene& s) {
            return "<ilp.Scene " + s.scene->source() + ": " + std::to_string(s.scene->triangle_count()) + " triangles, " +
                   std::to_string(s.scene->materials().size()) + " materials>";
        });
}

}  // namespace ilp::python
