// Shared declarations of the Python binding (module `ilp._core`). One concept per file:
//   scene_binding.cpp      Scene from a file or from numpy arrays
//   goal_binding.cpp       Goal from a file or JSON text (the Python side turns a dict into JSON)
//   estimators_binding.cpp the estimator plugins found
//   run_cancellable.cpp    runs a long stage on a worker thread, GIL released; progress, Ctrl-C, cancel
//   solve_binding.cpp      the pipeline of `ilp solve`, with its defaults
//   result_binding.cpp     a solved design: numpy arrays, the design JSON, render()
//   session_binding.cpp    ilp::Session: re-solves after goal edits, the matrix kept
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/pybind11.h>

#include "ilp/ilp.hpp"
#include "ilp/design_outputs.hpp"
#include "ilp/output.hpp"
#include "ilp/reachability.hpp"
#include "ilp/render.hpp"
#include "ilp/report.hpp"
#include "ilp/requirements.hpp"

namespace ilp::python {

namespace py = pybind11;

// A scene and how it was made (recorded in the design like `ilp solve` records --scale/--up).
struct PyScene {
    std::shared_ptr<const Scene> scene;
    float scale = 1.0f;
    std::string up = "y";
    std::string path;  // file it was loaded from, or "" for arrays
};

struct PyGoal {
    Goal goal;
    std::string path;  // file it was loaded from, or "" for a dict / text
};

// Everything a design needs after the solve: render() reuses the estimator and the sensors.
struct SolveState {
    std::shared_ptr<const Scene> scene;
    Goal goal;
    std::string scene_label, goal_label;
    std::vector<std::string> inputs;  // never overwritten by outputs
    std::unique_ptr<PluginRegistry> registry;
    std::unique_ptr<RadianceEstimator> estimator;  // destroyed before the registry (declared after)
    ReachableSensors reach;
    LightDesign design;
    std::string design_json;
    std::vector<Rgb> predicted;  // per sensor, from the design's lights through the estimator
    std::vector<std::string> messages;
    std::vector<std::string> files;  // written by solve(render=...)
    std::string report_text;
    // A requirements goal (ilp::solve_requirements): the design's compliance at the independent
    // check sensors (the report's sensors, as `ilp solve` writes it).
    std::optional<RequirementDesign> requirements;
    SensorSet check_sensors;
    ~SolveState() { estimator.reset(); }
};

// Runs `work` on a worker thread with the GIL released. The calling thread delivers progress to
// `callback(stage, fraction)` (a Python callable or None; returning False cancels), polls
// Ctrl-C (KeyboardInterrupt) and `cancel` (an object with is_set(), e.g. threading.Event, or
// None) every 50 ms; a cancel request reaches the library's CancelToken, which every long stage
// polls. Raises ilp.Cancelled (or KeyboardInterrupt, or the callback's exception) afterwards.
void run_cancellable(const std::function<void(const Progress&)>& work, const py::object& callback,
                     const py::object& cancel);

void bind_scene(py::module_& m);
void bind_goal(py::module_& m);
void bind_estimators(py::module_& m);
void bind_solve(py::module_& m);
void bind_result(py::module_& m);
void bind_session(py::module_& m);

}  // namespace ilp::python
