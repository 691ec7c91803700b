// The module ilp._core; the package ilp (python/ilp/__init__.py) is its documented front.
#include "bindings.hpp"

PYBIND11_MODULE(_core, m) {
    namespace py = pybind11;
    using namespace ilp::python;
    m.doc() = "libilp: inverse lighting design (binding of the C++ library)";
    m.attr("__version__") = ILP_VERSION_STRING;
    auto error = py::register_exception<ilp::Error>(m, "Error", PyExc_RuntimeError);
    py::register_exception<ilp::Cancelled>(m, "Cancelled", error.ptr());
    bind_scene(m);
    bind_goal(m);
    bind_estimators(m);
    bind_result(m);
    bind_solve(m);
    bind_session(m);
}
