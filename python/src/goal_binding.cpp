// ilp._core.Goal: what illumination is wanted where (README "Goal files"), from a file or JSON text.
#include <pybind11/stl.h>

#include "bindings.hpp"

namespace ilp::python {

void bind_goal(py::module_& m) {
    py::class_<PyGoal>(m, "Goal", "A goal: regions with targets, a painted goal or a ground truth.")
        .def_static("load", [](const std::string& path) { return PyGoal{Goal::load(path), path}; }, py::arg("path"),
                    "Parses a goal JSON file.")
        .def_static("parse", [](const std::string& text, const std::string& source) { return PyGoal{Goal::parse(text, source), ""}; },
                    py::arg("text"), py::arg("source") = "<dict>", "Parses goal JSON text.")
        .def_property_readonly("kind", [](const PyGoal& g) {
            switch (g.goal.kind) {
                case GoalKind::Painted: return "painted";
                case GoalKind::GroundTruth: return "ground_truth";
                case GoalKind::Requirements: return "requirements";
                default: return "regions";
            }
        })
        .def_property_readonly("unit", [](const PyGoal& g) { return g.goal.unit; })
        .def_property_readonly("flux_unit", [](const PyGoal& g) { return flux_unit_for(g.goal.unit); })
        .def_property_readonly("sensor_count", [](const PyGoal& g) { return g.goal.sensor_count; })
        .def_property_readonly("seed", [](const PyGoal& g) { return g.goal.seed; })
        .def_property_readonly("source", [](const PyGoal& g) { return g.goal.source; })
        .def_property_readonly("regions", [](const PyGoal& g) {
            std::vector<std::string> r;
            for (const auto& x : g.goal.regions) r.push_back(x.name);
            return r;
        })
        .def("__repr__", [](const PyGoal& g) {
            return "<ilp.Goal " + g.goal.source + ": " + std::to_string(g.goal.regions.size()) + " regions, " + g.goal.unit + ">";
        });
}

}  // namespace ilp::python
