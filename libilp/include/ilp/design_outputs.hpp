// Everything a designer looks at after a solve, written into one folder:
//   goal.png result.png error.png          perspective views (user or automatic camera)
//   plan_goal.png plan_result.png plan_error.png   top-down plans, ceilings cut away
//   plan_reachable.png                     where light can arrive (with an admissible space)
//   plot_cuts.svg plot_annealing.svg       solver history (paper Fig. 8, Fig. 5)
//   design.gltf                            scene + lights (KHR_lights_punctual)
//   report.txt report.json                 illuminance per region, lights
//   sensors_goal.ply sensors_result.ply sensors_error.ply   coloured sensor clouds
//   sensors.csv                            per sensor: position, normal, region, target, result
#pragma once
#include "ilp/export.hpp"
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "ilp/design.hpp"
#include "ilp/goal.hpp"
#include "ilp/progress.hpp"
#include "ilp/render.hpp"
#include "ilp/report.hpp"
#include "ilp/sensor.hpp"

namespace ilp {

class Scene;
class RadianceEstimator;
class AdmissibleSpace;

struct DesignOutputOptions {
    int width = 640, height = 480;     // perspective views
    std::optional<Camera> camera;      // default: auto_camera()
    int plan_width = 800;              // plan views (height follows the footprint)
    float cut_fraction = 0.9f;         // plan / auto camera: cut this far up the bounds
    std::optional<float> cut_height;   // or at this height (scene units along up): multi-storey scenes
    bool shade_by_albedo = false;
    bool perspective = true;           // goal/result/error.png
    bool plan = true;                  // plan_*.png
    bool gltf = true, plots = true, report = true, ply = true;
    std::vector<std::string> protected_inputs;  // never overwritten (scene, goal, design files)
    const AdmissibleSpace* space = nullptr;     // when set: plan_reachable.png (render_reachability)
    // More files of the same run, written into the folder with the rest (e.g. the design that
    // `ilp solve --out DIR/result.json --render DIR` writes): plain names, none of the above.
    std::vector<std::pair<std::string, std::string>> extra_files;
    // The pictures' irradiance per pixel through this estimator instead (null: the estimator), e.g.
    // the report's GI estimator at fewer paths per pixel; must know the scene (sensors replaced).
    RadianceEstimator* picture_estimator = nullptr;
    std::string run_description;       // written into the folder's marker file
    Progress progress;
};

struct DesignOutputs {
    std::vector<std::string> files;    // paths written, in order
    IlluminanceReport report;
    double seconds = 0;
};

// Writes the folder as one unit: into a fresh hidden sibling, which then replaces `dir` (see
// the marker file .ilp-output). `dir` must be absent, empty or a previous run's output folder,
// and must hold none of options.protected_inputs; a failure leaves the previous folder as it
// was. The estimator must already know the scene; its sensors are replaced (pixels, then the
// sensors). Throws ilp::Error naming the file that failed.
ILP_API DesignOutputs write_design_outputs(const std::string& dir, const Scene& scene, const Goal& goal,
                                   const SensorSet& sensors, const LightDesign& design,
                                   RadianceEstimator& estimator, const DesignOutputOptions& options = {});

// The refusals of write_design_outputs that need no computation (the folder, the inputs, the
// extra file names), so that a caller can make them before a long solve.
ILP_API void check_design_outputs(const std::string& dir, const DesignOutputOptions& options = {});

// Where a design file `out` lies relative to the output folder `dir`: its file name when it lies
// directly in the folder (the caller then writes it as one of the folder's extra_files, with the
// rest of the run, since the folder is replaced as a whole), empty when it lies outside. Throws
// ilp::Error when `out` names the folder itself or lies in one of its subfolders. The labels name
// the two paths in the message as the caller's user knows them (e.g. "--out", "--render folder").
ILP_API std::string design_file_in_outputs(const std::string& out, const std::string& dir,
                                   const std::string& out_label = "design file",
                                   const std::string& dir_label = "output folder");

}  // namespace ilp
