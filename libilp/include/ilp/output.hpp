// Writing results. Every writer goes through write_file_atomic: a temporary file beside the
// target, then rename(), so an existing output is never left half-written.
#pragma once
#include "ilp/export.hpp"
#include <string>
#include <vector>

#include "ilp/design.hpp"
#include "ilp/sensor.hpp"

namespace ilp {

// Writes `content` to `path` atomically. Throws ilp::Error naming the path on failure, and
// refuses to overwrite any path listed in `protected_inputs` (inputs are never outputs).
ILP_API void write_file_atomic(const std::string& path, const std::string& content,
                       const std::vector<std::string>& protected_inputs = {});

// The checks write_file_atomic makes before writing (not an input — also through a link —, not
// a folder, its folder exists), on their own: a caller runs them before a long computation so
// a bad output path fails in a second, not after the solve.
ILP_API void check_output_path(const std::string& path, const std::vector<std::string>& protected_inputs = {});

// Sensors as a coloured PLY point cloud: position, normal and one RGB value per sensor
// (e.g. the target, the result, or the error), tone-mapped to 8 bits by dividing by `scale`
// (0 = the maximum value).
ILP_API void write_sensors_ply(const std::string& path, const SensorSet& sensors,
                       const std::vector<Rgb>& values, float scale = 0.0f);

// The design as JSON (schema at the top of libilp/src/report/design_json.cpp; README "What a
// solve writes"), and back.
// The per-cut curve (light count, tree and annealed errors, convergence) is always written,
// compactly; the per-cut light lists, which grow with the square of the light count (33 MB for
// a 34-light design), only on request. The reader takes files with or without them.
struct DesignJsonOptions {
    bool cut_lights = false;  // write cuts[].lights and cuts[].annealed_lights
};
ILP_API std::string design_to_json(const LightDesign& design, const DesignJsonOptions& options = {});
ILP_API LightDesign design_from_json(const std::string& json_text, const std::string& source_name);
ILP_API void write_design_json(const std::string& path, const LightDesign& design,
                       const std::vector<std::string>& protected_inputs = {},
                       const DesignJsonOptions& options = {});
ILP_API LightDesign read_design_json(const std::string& path);

}  // namespace ilp
