// ilp._core.Result: a solved design as numpy arrays and JSON, and render() for its pictures.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.hpp"

namespace ilp::python {

using State = std::shared_ptr<SolveState>;

template <class F>
static py::array_t<double> rows3(size_t n, F value) {
    py::array_t<double> a({py::ssize_t(n), py::ssize_t(3)});
    auto w = a.mutable_unchecked<2>();
    for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c) w(py::ssize_t(i), c) = value(i, c);
    return a;
}

static py::dict render(const State& st, const std::string& dir, int width, int height, int plan_width, float cut,
                       std::optional<float> cut_height, const std::string& camera, bool albedo,
                       const py::object& callback, const py::object& cancel) {
    if (width <= 0 || height <= 0 || width > 16384 || height > 16384)
        throw py::value_error("width and height must lie in 1 .. 16384");
    if (plan_width <= 0 || plan_width > 16384) throw py::value_error("plan_width must lie in 1 .. 16384");
    if (!(cut > 0.0f && cut <= 1.0f)) throw py::value_error("cut must be in (0, 1]");
    if (cut_height && !std::isfinite(*cut_height)) throw py::value_error("cut_height must be a finite number");
    DesignOutputOptions o;
    o.protected_inputs = st->inputs;
    o.width = width;
    o.height = height;
    o.plan_width = plan_width;
    o.cut_fraction = cut;
    o.cut_height = cut_height;
    o.shade_by_albedo = albedo;
    if (!camera.empty()) o.camera = parse_camera(camera, *st->scene, width, height, "camera");
    o.run_description = "ilp render (Python) of a design for " + st->scene_label;
    if (st->reach.space.valid()) o.space = &st->reach.space;
    check_design_outputs(dir, o);
    DesignOutputs outs;
    run_cancellable(
        [&](const Progress& progress) {
            DesignOutputOptions ro = o;
            ro.progress = progress;
            // A requirements goal's report is its compliance at the independent check sensors.
            const SensorSet& report_sensors = st->requirements ? st->check_sensors : st->reach.sensors;
            outs = write_design_outputs(dir, *st->scene, st->goal, report_sensors, st->design, *st->estimator, ro);
            // The estimator's sensors were replaced by pixels: give it the goal's back.
            st->estimator->set_sensors(sensor_points(st->reach.sensors));
        },
        callback, cancel);
    py::dict r;
    r["files"] = outs.files;
    r["report"] = report_to_text(outs.report);
    r["seconds"] = outs.seconds;
    return r;
}

// The compliance of a requirements design at the independent check sensors (None otherwise):
// what `ilp solve` prints as its table, region by region, and the design's power.
static py::object compliance(const State& st) {
    if (!st->requirements) return py::none();
    const RequirementDesign& rd = *st->requirements;
    const ComplianceReport& c = rd.check;
    py::list regions;
    for (const RegionCompliance& g : c.regions) {
        py::dict r;
        r["name"] = g.name;
        py::dict q;
        q["dark"] = g.required.dark;
        q["maintained"] = g.required.dark ? py::object(py::none()) : py::object(py::float_(g.required.maintained));
        q["uniformity"] = g.required.uniformity > 0 ? py::object(py::float_(g.required.uniformity)) : py::object(py::none());
        q["max"] = g.required.dark ? py::object(py::float_(c.dark_level))
                                   : (g.required.max ? py::object(py::float_(*g.required.max)) : py::object(py::none()));
        r["required"] = q;
        r["sensors"] = g.sensors;
        r["mean"] = g.mean;
        r["min"] = g.min;
        r["max"] = g.max;
        r["maintained"] = g.maintained;
        r["uniformity_u0"] = g.uniformity;
        r["compliant"] = g.compliant;
        r["failure"] = g.failure;
        regions.append(r);
    }
    py::list routes;
    for (const RequirementRoute& x : rd.routes) {
        py::dict r;
        r["name"] = x.name;
        r["found"] = x.found;
        r["compliant"] = x.compliant;
        r["lights"] = x.lights;
        r["rounds"] = x.rounds;
        r["power"] = x.power;
        routes.append(r);
    }
    py::dict out;
    out["compliant"] = c.compliant;
    out["check_sensors"] = c.sensors;
    out["maintenance_factor"] = c.maintenance_factor;
    out["dark_level"] = c.dark_level;
    out["regions"] = regions;
    out["power"] = rd.power;
    out["relaxation_power"] = rd.relaxation_power;
    out["installed_watts"] = st->design.installed_watts;
    out["watts_per_m2"] = st->design.watts_per_m2;
    out["rounds"] = rd.rounds;
    out["positions"] = rd.positions;
    out["routes"] = routes;
    out["notes"] = rd.notes;
    return std::move(out);
}

void bind_result(py::module_& m) {
    py::class_<SolveState, State>(m, "Result", "A solved light design.")
        .def_property_readonly("positions", [](const State& s) {
            const auto& L = s->design.lights;
            return rows3(L.size(), [&](size_t i, int c) { return double(L[i].position[c]); });
        })
        .def_property_readonly("flux", [](const State& s) {
            const auto& L = s->design.lights;
            return rows3(L.size(), [&](size_t i, int c) { return double(L[i].flux[c]); });
        })
        .def_property_readonly("error", [](const State& s) { return s->design.error; })
        .def_property_readonly("error_before_refine", [](const State& s) { return s->design.error_before_refine; })
        .def_property_readonly("bound_error", [](const State& s) { return s->design.bound_error; })
        .def_property_readonly("goal_unit", [](const State& s) { return s->design.goal_unit; })
        .def_property_readonly("flux_unit", [](const State& s) { return s->design.flux_unit; })
        .def_property_readonly("estimator", [](const State& s) { return s->design.estimator; })
        .def_property_readonly("candidate_count", [](const State& s) { return s->design.candidate_count; })
        .def_property_readonly("sensor_positions", [](const State& s) {
            const auto& S = s->reach.sensors;
            return rows3(S.size(), [&](size_t i, int c) { return double(S[i].position[c]); });
        })
        .def_property_readonly("sensor_normals", [](const State& s) {
            const auto& S = s->reach.sensors;
            return rows3(S.size(), [&](size_t i, int c) { return double(S[i].normal[c]); });
        })
        .def_property_readonly("sensor_targets", [](const State& s) {
            const auto& S = s->reach.sensors;
            return rows3(S.size(), [&](size_t i, int c) { return double(S[i].target[c]); });
        })
        .def_property_readonly("sensor_weights", [](const State& s) {
            const auto& S = s->reach.sensors;
            py::array_t<double> a(py::ssize_t(S.size()));
            auto w = a.mutable_unchecked<1>();
            for (size_t i = 0; i < S.size(); ++i) w(py::ssize_t(i)) = S[i].weight;
            return a;
        })
        .def_property_readonly("sensor_regions", [](const State& s) {
            const auto& S = s->reach.sensors;
            py::array_t<int64_t> a(py::ssize_t(S.size()));
            auto w = a.mutable_unchecked<1>();
            for (size_t i = 0; i < S.size(); ++i) w(py::ssize_t(i)) = S[i].region;
            return a;
        })
        .def_property_readonly("illuminance", [](const State& s) {
            const auto& P = s->predicted;
            return rows3(P.size(), [&](size_t i, int c) { return double(P[i][c]); });
        })
        .def_property_readonly("design_json", [](const State& s) { return s->design_json; })
        .def_property_readonly("messages", [](const State& s) { return s->messages; })
        .def_property_readonly("files", [](const State& s) { return s->files; })
        .def_property_readonly("report", [](const State& s) { return s->report_text; })
        .def_property_readonly("compliance", &compliance,
                               "a requirements goal's compliance at the independent check sensors (None otherwise)")
        .def("render", &render, py::arg("dir"), py::arg("width") = 640, py::arg("height") = 480,
             py::arg("plan_width") = 800, py::arg("cut") = 0.9f, py::arg("cut_height") = py::none(),
             py::arg("camera") = "", py::arg("albedo") = false, py::arg("progress") = py::none(),
             py::arg("cancel") = py::none(), "Writes the pictures, plots, glTF and report of `ilp render` into dir.");
}

}  // namespace ilp::python
