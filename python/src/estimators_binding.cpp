// ilp._core.estimators(): the estimator plugins the registry finds, and the files it refused.
#include <pybind11/stl.h>

#include "bindings.hpp"

namespace ilp::python {

void bind_estimators(py::module_& m) {
    m.def(
        "estimators",
        [](const std::vector<std::string>& plugin_path) {
            std::unique_ptr<PluginRegistry> registry;
            {
                py::gil_scoped_release release;
                registry = std::make_unique<PluginRegistry>(plugin_path);
            }
            py::list out;
            for (const PluginRecord& r : registry->records()) {
                py::dict d;
                d["name"] = r.info.name;
                d["version"] = r.info.version;
                d["description"] = r.info.description;
                d["details"] = r.info.details;
                d["abi_version"] = r.info.abi_version;
                d["path"] = r.path;
                d["usable"] = r.usable;
                d["reason"] = r.reason;
                out.append(d);
            }
            return out;
        },
        py::arg("plugin_path") = std::vector<std::string>{},
        "Every plugin file found (name, version, description, details, abi_version, path, usable, reason).");
    m.def("default_plugin_folder", &PluginRegistry::default_plugin_folder);
}

}  // namespace ilp::python
