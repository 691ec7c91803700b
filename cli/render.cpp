// `ilp render`: pictures, plots, glTF and the illuminance report for a design (result JSON).
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <utility>
#include <sstream>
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

static const std::string* recorded(const LightDesign& d, const std::string& key) {
    for (const auto& kv : d.options)
        if (kv.first == key) return &kv.second;
    return nullptr;
}

// Returns whether the design's own GI estimator was adopted.
static bool adopt_design_options(const LightDesign& d, const std::string& design_path, const po::variables_map& vm,
                                 SceneArgs& scene, GoalArgs& goal, EstimatorArgs& est) {
    bool adopted_gi = false;
    auto given = [&](const char* option) { return vm.count(option) && !vm[option].defaulted(); };
    if (const std::string* s = recorded(d, "scale")) {
        char* end = nullptr;
        const float v = std::strtof(s->c_str(), &end);
        if (end == s->c_str() || *end || !(v > 0) || !std::isfinite(v))
            throw Error(design_path, 0, "options.scale: '" + *s + "' is not a positive number");
        if (!given("scale")) scene.scale = v;
        else if (scene.scale != v)
            throw UsageError("--scale " + option_number(scene.scale) + " differs from the scale " + *s + " the design " +
                             design_path + " was solved with (its lights would sit elsewhere): leave --scale out or give " + *s);
    }
    if (const std::string* s = recorded(d, "up")) {
        if (!given("up")) scene.up = *s;
        else if (parse_up_axis(scene.up) != parse_up_axis(*s))
            throw UsageError("--up " + scene.up + " differs from the up axis '" + *s + "' the design " + design_path +
                             " was solved with: leave --up out or give " + *s);
    }
    // Another scene or goal file than the solve's: allowed (a moved or edited file), but said.
    for (const auto& [key, given_path] : {std::pair<const char*, std::string>{"scene", scene.path}, {"goal", goal.path}}) {
        const std::string* s = recorded(d, key);
        std::error_code ec;
        if (s && std::filesystem::exists(*s, ec) && std::filesystem::exists(given_path, ec) &&
            !std::filesystem::equivalent(*s, given_path, ec))
            std::cerr << "warning: the design " << design_path << " was solved for the " << key << " " << *s
                      << "; rendering it with " << given_path << "\n";
    }
    if (const std::string* s = recorded(d, "sensors"); s && !given("sensors")) goal.sensors = std::atoi(s->c_str());
    if (const std::string* s = recorded(d, "sensor_seed"); s && !given("sensor-seed")) goal.seed = std::atoll(s->c_str());
    // A design through the GI stage was judged with its GI estimator: evaluate it with that one.
    const std::string* gi = recorded(d, "gi_estimator");
    const char* name_key = gi ? "gi_estimator" : "estimator";
    const char* options_key = gi ? "gi_estimator_options" : "estimator_options";
    if (const std::string* s = recorded(d, name_key); s && !given("estimator")) {
        est.name = *s;
        adopted_gi = gi != nullptr;
        if (!given("estimator-option"))
            if (const std::string* eo = recorded(d, options_key)) {
                est.options.clear();
                std::istringstream words(*eo);
                for (std::string w; words >> w;) est.options.push_back(w);
            }
    }
    return adopted_gi;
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
        ("out", po::value(&out_dir)->required(), "output folder, replaced as a whole (new, empty, or an earlier ilp output folder)")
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

    // The design first: the options it records (scale, up, sensors, estimator) are what its
    // lights were placed for. Not given: use them; given differently for the geometry: refuse.
    const LightDesign design = read_design_json(design_path);
    const bool gi = adopt_design_options(design, design_path, *vm, scene_args, goal_args, est_args);
    // The sampling of reachable sensors depends on these: the design's, unless given here.
    if (const std::string* k = recorded(design, "keep_unreachable"); k && *k == "true") cand_args.keep_unreachable = true;
    if (const std::string* k = recorded(design, "allow_outside"); k && *k == "true") cand_args.allow_outside = true;
    if (const std::string* b = recorded(design, "box"); b && cand_args.box.empty()) {
        std::istringstream words(*b);
        for (float v; words >> v;) cand_args.box.push_back(v);
        if (cand_args.box.size() != 6) throw Error(design_path, 0, "options.box: '" + *b + "' is not 6 numbers");
    }
    DesignOutputOptions o;
    o.protected_inputs = {scene_args.path, goal_args.path, design_path};
    o.run_description = "ilp render --design " + design_path + " --scene " + scene_args.path + " --goal " + goal_args.path;
    check_design_outputs(out_dir, o);
    const Scene scene = load_scene(scene_args);
    const Goal goal = load_goal(goal_args);
    auto registry = make_registry(est_args);
    auto estimator = make_estimator(est_args, *registry);
    o.protected_inputs = run_inputs({scene_args.path, goal_args.path, design_path}, &scene, registry.get());
    check_design_outputs(out_dir, o);
    estimator->set_scene(scene);
    const ReachableSensors reach = make_sensors(scene, goal, estimator.get(), candidate_options(cand_args, *vm, goal),
                                                keep_unreachable(cand_args, goal));
    const SensorSet& sensors = reach.sensors;

    parse_picture_size(size_text, "--size", o.width, o.height);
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
    o.progress = progress_bar();
    if (reach.space.valid()) o.space = &reach.space;
    // A GI design: pictures through the same GI estimator at a few paths per pixel.
    std::unique_ptr<RadianceEstimator> picture_estimator;
    if (gi) {
        picture_estimator = make_estimator(gi_picture_args(est_args), *registry);
        picture_estimator->set_scene(scene);
        o.picture_estimator = picture_estimator.get();
    }
    const DesignOutputs out = write_design_outputs(out_dir, scene, goal, sensors, design, *estimator, o);
    std::cout << report_to_text(out.report) << "\n";
    for (const auto& f : out.files) std::cout << "wrote " << f << "\n";
    std::printf("outputs written in %.2f s (estimator %s)\n", out.seconds, estimator->info().name.c_str());
    return 0;
}

ILP_CLI_COMMAND("render", "pictures, plots, glTF and an illuminance report of a design", run_render);

}  // namespace ilp::cli
