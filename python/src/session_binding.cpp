// ilp._core.Session: ilp::Session (ilp/session.hpp) for interactive edits from Python. It keeps
// the scene, the estimator, the sensors, the candidates, the contribution matrix and the last
// design; solve(goal) re-solves warm after an edit of targets or weights. The placement is the
// first goal's (as ilp.solve() takes it from the goal file) with the candidate count given here.
#include <memory>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "ilp/session.hpp"

namespace ilp::python {

namespace {

struct PySession {
    std::shared_ptr<const Scene> scene;
    std::unique_ptr<PluginRegistry> registry;
    std::unique_ptr<RadianceEstimator> estimator;  // destroyed before the registry
    std::unique_ptr<Session> session;
    std::optional<Placement> placement;            // the first goal's
    size_t candidates = 20000;
    SolveOptions solve;
    ~PySession() {
        session.reset();
        estimator.reset();
    }
};

py::dict solve_session(PySession& s, const PyGoal& goal) {
    const Goal& g = goal.goal;
    if (!s.session) {
        SessionOptions so;
        so.candidates = apply_placement(CandidateOptions{}, g.placement);
        so.candidates.target_count = s.candidates;
        so.keep_unreachable = g.placement.keep_unreachable.value_or(false);
        s.session = std::make_unique<Session>(s.scene, *s.estimator, so);
    }
    LightDesign d;
    {
        py::gil_scoped_release release;
        d = s.session->solve(g, s.solve);
        d.flux_unit = flux_unit_for(g.unit);
    }
    const SessionReport& r = s.session->last_report();
    py::dict out;
    out["design_json"] = design_to_json(d);
    out["error"] = d.error;
    out["bound_error"] = d.bound_error;
    out["lights"] = d.lights.size();
    out["matrix_reused"] = r.matrix_reused;
    out["warm_started"] = r.warm_started;
    out["warm_kept"] = r.warm_kept;
    out["warm_error"] = r.warm_error;
    out["cold_error"] = r.cold_error;
    out["reason"] = r.reason;
    out["seconds"] = r.seconds;
    return out;
}

}  // namespace

void bind_session(py::module_& m) {
    py::class_<PySession>(m, "Session", "Interactive edits: a scene kept with its matrix and last design (ilp::Session).")
        .def(py::init([](const PyScene& scene, const std::string& estimator, const std::vector<std::string>& plugin_path,
                         size_t candidates, unsigned long long seed, unsigned threads) {
                 if (candidates == 0) throw py::value_error("candidates must be > 0");
                 if (threads > 1024) throw py::value_error("threads must lie in 0 .. 1024");
                 auto s = std::make_unique<PySession>();
                 s->scene = scene.scene;
                 s->registry = std::make_unique<PluginRegistry>(plugin_path);
                 s->estimator = s->registry->create(estimator, {});
                 s->estimator->set_scene(*s->scene);
                 s->candidates = candidates;
                 s->solve.seed = seed;
                 s->solve.threads = threads;
                 return s;
             }),
             py::arg("scene"), py::arg("estimator") = "direct", py::arg("plugin_path") = std::vector<std::string>{},
             py::arg("candidates") = 20000, py::arg("seed") = 1, py::arg("threads") = 0)
        .def("solve", &solve_session, py::arg("goal"),
             "Solves the goal; warm from the last design after an edit of targets or weights.")
        .def_property_readonly("matrix_computations",
                               [](const PySession& s) { return s.session ? s.session->matrix_computations() : 0; });
}

}  // namespace ilp::python
