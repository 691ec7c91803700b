// `ilp render`: pictures, plots, glTF and the illuminance report for a design (result JSON).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "command.hpp"
#include "common.hpp"
#include "ilp/design_outputs.hpp"
#include "ilp/error.hpp"
#include "ilp/output.hpp"

namespace ilp::cli {

static void parse_size(const std::string& text, int& w, int& h) {
    const size_t x = text.find_first_of("xX");
    try {
        if (x == std::string::npos) throw std::invalid_argument(text);
        size_t a = 0, b = 0;
        w = std::stoi(text.substr(0, x), &a);
        h = std::stoi(text.substr(x + 1), &b);
        if (a != x || b != text.size() - x - 1 || w <= 0 || h <= 0 || w > 16384 || h > 16384)
            throw std::invalid_argument(text);
    } catch (const std::exception&) {
        throw UsageError("--size must be WIDTHxHEIGHT with each between 1 and 16384, e.g. 640x480 (got '" + text + "')");
    }
}

static int run_render(const std::vector<std::string>& args) {
    SceneArgs scene_args;
    GoalArgs goal_args;
    EstimatorArgs est_args;
    CandidateArgs cand_args;
    std::string design_path, out_dir, camera_text, size_text = "640x480";
    int plan_width = 800;
    float cut = 0.9f;
    bool albedo = false;
    po::options_description desc("options");
    add_scene_options(desc, scene_args);
    add_goal_options(desc, goal_args);
    add_estimator_options(desc, est_args);
    add_candidate_options(desc, cand_args);
    desc.add_options()
        ("design", po::value(&design_path)->required(), "result JSON written by `ilp solve`")
        ("out", po::value(&out_dir)->required(), "output folder (created when needed)")
        ("camera", po::value(&camera_text), "px,py,pz,lx,ly,lz,fov (default: a corner view with the ceilings cut away)")
        ("size", po::value(&size_text)->default_value("640x480"), "perspective picture size WxH")
        ("plan-width", po::value(&plan_width)->default_value(800), "plan picture width (height follows the floor plan)")
        ("cut", po::value(&cut)->default_value(0.9f), "cut-away height as a fraction of the scene height (plan, default camera)")
        ("cut-height", po::value<float>(), "cut-away height in scene units along up (overrides --cut; for multi-storey scenes)")
        ("albedo", po::bool_switch(&albedo), "shade the pictures by surface albedo (a render, not a light meter)");
    auto vm = parse_command_line(args, desc,
                                 "ilp render --scene S --goal G --design result.json --out DIR "
                                 "[--estimator E] [--camera px,py,pz,lx,ly,lz,fov] [--size WxH]");
    if (!vm) return 0;
    if (!(cut > 0.0f && cut <= 1.0f)) throw UsageError("--cut must be in (0, 1]");
    if (plan_width <= 0 || plan_width > 16384) throw UsageError("--plan-width must be between 1 and 16384");

    const Scene scene = load_scene(scene_args);
    const Goal goal = load_goal(goal_args);
    const LightDesign design = read_design_json(design_path);
    auto registry = make_registry(est_args);
    auto estimator = make_estimator(est_args, *registry);
    estimator->set_scene(scene);
    const ReachableSensors reach = make_sensors(scene, goal, estimator.get(), candidate_options(cand_args, *vm, goal),
                                                keep_unreachable(cand_args, goal));
    const SensorSet& sensors = reach.sensors;

    DesignOutputOptions o;
    parse_size(size_text, o.width, o.height);
    if (!camera_text.empty()) {
        try {
            o.camera = parse_camera(camera_text, scene, o.width, o.height, "--camera");
        } catch (const Error& e) {
            throw UsageError(e.what());
        }
    }
    o.plan_width = plan_width;
    o.cut_fraction = cut;
    if (vm->count("cut-height")) {
        const float h = (*vm)["cut-height"].as<float>();
        if (!std::isfinite(h)) throw UsageError("--cut-height must be a finite number");
        o.cut_height = h;
    }
    o.shade_by_albedo = albedo;
    o.protected_inputs = {scene_args.path, goal_args.path, design_path};
    o.progress = progress_bar();
    if (reach.space.valid()) o.space = &reach.space;
    const DesignOutputs out = write_design_outputs(out_dir, scene, goal, sensors, design, *estimator, o);
    std::cout << report_to_text(out.report) << "\n";
    for (const auto& f : out.files) std::cout << "wrote " << f << "\n";
    std::printf("outputs written in %.2f s (estimator %s)\n", out.seconds, estimator->info().name.c_str());
    return 0;
}

ILP_CLI_COMMAND("render", "pictures, plots, glTF and an illuminance report of a design", run_render);

}  // namespace ilp::cli
