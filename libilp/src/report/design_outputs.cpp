// One call that writes everything a designer looks at after a solve (see design_outputs.hpp).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "ilp/admissible_space.hpp"
#include "ilp/design_outputs.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/plugin_abi.h"
#include "ilp/gltf.hpp"
#include "ilp/output.hpp"
#include "ilp/scene.hpp"
#include "render/isolux_plan.hpp"
#include "core/staged_folder.hpp"
#include "core/number_text.hpp"

namespace ilp {

namespace {

std::string percent(double v) {
    return ::ilp::core::printf_number("%.2f %%", v);
}

const char* kind_name(GoalKind k) {
    switch (k) {
        case GoalKind::Regions: return "regions";
        case GoalKind::Painted: return "painted";
        case GoalKind::GroundTruth: return "ground truth";
        case GoalKind::Requirements: return "requirements";
    }
    return "?";
}

float grey_of(Rgb c) { return (c.r + c.g + c.b) / 3.0f; }

const char* const kOutputNames[] = {"goal.png", "result.png", "error.png", "plan_goal.png", "plan_result.png",
                                    "plan_error.png", "plan_reachable.png", "plot_cuts.svg", "plot_annealing.svg", "design.gltf",
                                    "report.txt", "report.json", "sensors_goal.ply", "sensors_result.ply",
                                    "sensors_error.ply", ilp::core::kMarkerName};

}  // namespace

void check_design_outputs(const std::string& dir, const DesignOutputOptions& o) {
    ilp::core::check_replaceable_folder(dir, o.protected_inputs);
    for (const auto& extra : o.extra_files) {
        const std::string& name = extra.first;
        if (name.empty() || name.find('/') != std::string::npos || name == "." || name == "..")
            throw Error(dir, 0, "'" + name + "' is not a plain file name for a file of the output folder");
        for (const char* own : kOutputNames)
            if (name == own)
                throw Error((std::filesystem::path(dir) / name).string(), 0,
                            "is a file the render writes itself; write the design under another name");
    }
}

std::string design_file_in_outputs(const std::string& out, const std::string& dir, const std::string& out_label,
                                   const std::string& dir_label) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path out_abs = fs::weakly_canonical(fs::absolute(out, ec), ec);
    fs::path dir_abs = fs::weakly_canonical(fs::absolute(dir, ec), ec).lexically_normal();
    if (!dir_abs.has_filename()) dir_abs = dir_abs.parent_path();
    if (out_abs == dir_abs)
        throw Error(out_label + " " + out + " names the " + dir_label + " itself: give the design a file name, e.g. " +
                    (fs::path(dir) / "result.json").string());
    if (out_abs.parent_path() == dir_abs) return out_abs.filename().string();
    auto d = dir_abs.begin();
    auto p = out_abs.begin();
    for (; d != dir_abs.end() && p != out_abs.end() && *d == *p; ++d, ++p) {}
    if (d == dir_abs.end() || (d->empty() && std::next(d) == dir_abs.end()))
        throw Error(out_label + " " + out + " lies in a subfolder of the " + dir_label + " " + dir +
                    ", which a render replaces as a whole: write the design beside it or directly in it");
    return {};
}

namespace {

// One run of write_design_outputs: the staging folder, the report's numbers and the exposure
// shared by every picture, and one step per family of files.
struct OutputsRun {
    const Scene& scene;
    const Goal& goal;
    const SensorSet& sensors;
    LightDesign design;
    RadianceEstimator& estimator;
    const DesignOutputOptions& o;
    ilp::core::StagedFolder folder;
    DesignOutputs out;
    std::string unit;
    std::vector<Rgb> at_sensors;
    float white = 0;
    bool isolux = false;
    float error_scale = 0;

    std::string path(const std::string& name) { return folder.staging_path(name); }
    void wrote(const std::string& p) {
        out.files.push_back(folder.final_path(std::filesystem::path(p).filename().string()));
    }

    // The report first: its sensor irradiance also sets the exposure when the goal is all zero.
    void report() {
        at_sensors = sensor_irradiance(sensors, design.lights, estimator, goal.luminaires);
        out.report = make_illuminance_report(goal, sensors, design, at_sensors);
        // The report names the estimator that computed its numbers (the design may have been searched
        // with another one), and whether they include interreflection.
        out.report.estimator = estimator.info().name;
        out.report.illumination = (estimator.info().capabilities & ILP_CAP_GLOBAL_ILLUMINATION) != 0
                                      ? "with interreflection (estimator " + estimator.info().name + ")"
                                      : "direct light only (no interreflection)";
        white = exposure_white(sensors);
        bool goal_is_dark = true;
        for (const auto& s : sensors) goal_is_dark = goal_is_dark && grey_of(s.target) <= 0;
        if (goal_is_dark) {
            SensorSet lit = sensors;
            for (size_t i = 0; i < lit.size(); ++i) lit[i].target = at_sensors[i];
            white = exposure_white(lit);
        }

        // Requirements goals: an isolux plan per region (named in the report, drawn below).
        isolux = o.plan && goal.kind == GoalKind::Requirements;
        if (isolux) {
            out.report.isolux_plans.assign(goal.regions.size(), std::string());
            for (size_t r = 0; r < goal.regions.size(); ++r)
                if (goal.regions[r].requirement) out.report.isolux_plans[r] = ilp::render::isolux_file_name(goal, r);
        }
        if (o.report) {
            write_file_atomic(path("report.txt"), report_to_text(out.report), o.protected_inputs);
            wrote(path("report.txt"));
            write_file_atomic(path("report.json"), report_to_json(out.report), o.protected_inputs);
            wrote(path("report.json"));
        }
    }

    // The pictures' irradiance per pixel: DesignOutputOptions::picture_estimator, else the report's.
    RadianceEstimator& picture_estimator() { return o.picture_estimator ? *o.picture_estimator : estimator; }

    // goal.png, result.png, error.png in perspective and plan, and plan_reachable.png.
    void pictures_of_views() {
        RadianceEstimator& pictures = picture_estimator();
        if (!(o.perspective || o.plan)) return;
        {
            Renderer renderer(scene);
            struct View {
                bool on;
                std::string prefix;
                Camera camera;
            };
            std::vector<View> views;
            views.push_back({o.perspective, "",
                             o.camera ? *o.camera : auto_camera(scene, o.width, o.height, o.cut_fraction)});
            views.push_back({o.plan, "plan_", plan_camera(scene, o.plan_width, 0, o.cut_fraction)});
            if (o.cut_height) {
                if (!o.camera) views[0].camera.cut_height = *o.cut_height;
                views[1].camera.cut_height = *o.cut_height;
            }
            // The pictures quote the error recomputed here at the sensors through this estimator, so
            // picture, report and colours agree even when the solver used another estimator.
            const std::string result_title = "result: " + std::to_string(design.lights.size()) + " lights, error " +
                                             percent(out.report.error_percent);
            for (const View& v : views) {
                if (!v.on) continue;
                o.progress.check();
                const SurfaceBuffer surfaces = renderer.trace(v.camera);
                const LinearImage result =
                    render_irradiance(renderer, surfaces, design.lights, pictures, o.progress, goal.luminaires);
                const LinearImage goal_img = render_goal(renderer, surfaces, goal, &pictures, o.progress);

                ToneMapOptions tm;
                tm.white = white;
                tm.shade_by_albedo = o.shade_by_albedo;
                tm.unit = unit;
                tm.title = std::string("goal (") + kind_name(goal.kind) + ")";
                Image g = tone_map(scene, surfaces, goal_img, tm);
                draw_light_markers(g, renderer, v.camera, design.lights);
                write_png(path(v.prefix + "goal.png"), g, o.protected_inputs);
                wrote(path(v.prefix + "goal.png"));

                tm.title = result_title;
                Image r = tone_map(scene, surfaces, result, tm);
                draw_light_markers(r, renderer, v.camera, design.lights);
                write_png(path(v.prefix + "result.png"), r, o.protected_inputs);
                wrote(path(v.prefix + "result.png"));

                ErrorMapOptions em;
                em.unit = unit;
                em.title = "result - goal (error " + percent(out.report.error_percent) + ")";
                em.scale = error_scale;  // the plan uses the perspective view's scale: one colour, one value
                Image e = error_map(surfaces, result, goal_img, em, &error_scale);
                draw_light_markers(e, renderer, v.camera, design.lights);
                write_png(path(v.prefix + "error.png"), e, o.protected_inputs);
                wrote(path(v.prefix + "error.png"));
                if (o.space && o.space->valid() && v.prefix == "plan_") {
                    // Seen from just above the lowest goal surface (unless the user cut elsewhere), so
                    // that the floor under furniture shows: furniture tops and walls are cut away.
                    Camera low = v.camera;
                    if (!o.cut_height && !sensors.empty()) {
                        const Vec3 up = scene.up();
                        float lowest = INFINITY;
                        for (const Sensor& s : sensors) lowest = std::min(lowest, dot(s.position, up));
                        const Vec3 ext = scene.bounds().extent();
                        const float height = std::fabs(up.x) * ext.x + std::fabs(up.y) * ext.y + std::fabs(up.z) * ext.z;
                        low.cut_height = lowest + std::max(0.02f * height, 10 * renderer.surface_offset());
                        low.cut_up = up;
                    }
                    const SurfaceBuffer floor = renderer.trace(low);
                    const LinearImage floor_goal = render_goal(renderer, floor, goal, &pictures, o.progress);
                    write_png(path("plan_reachable.png"), render_reachability(renderer, floor, floor_goal, *o.space),
                              o.protected_inputs);
                    wrote(path("plan_reachable.png"));
                }
            }
        }

    }

    // Requirements goals: an isolux plan per region.
    void isolux_plans() {
        RadianceEstimator& pictures = picture_estimator();
        if (isolux) {
            for (size_t r = 0; r < goal.regions.size(); ++r) {
                if (out.report.isolux_plans[r].empty()) continue;
                o.progress.check();
                const RegionCompliance* c = out.report.has_compliance && r < out.report.compliance.regions.size()
                                                ? &out.report.compliance.regions[r]
                                                : nullptr;
                const ilp::render::IsoluxPlan plan = ilp::render::isolux_plan(
                    scene, goal, r, sensors, design.lights, pictures, c, 96, std::min(o.plan_width, 1600));
                write_png(path(out.report.isolux_plans[r]), plan.image, o.protected_inputs);
                wrote(path(out.report.isolux_plans[r]));
            }
        }

    }

    // The sensors as coloured point clouds and as numbers.
    void sensor_files() {
        namespace fs = std::filesystem;
        if (o.ply) {
            // write_sensors_ply takes no protected-inputs list: guard the inputs here.
            for (const char* name : {"sensors_goal.ply", "sensors_result.ply", "sensors_error.ply"})
                for (const auto& input : o.protected_inputs) {
                    std::error_code e2;
                    if (!input.empty() && fs::exists(path(name), e2) && fs::equivalent(path(name), input, e2))
                        throw Error(path(name), 0, "refusing to overwrite an input file with an output");
                }
            std::vector<Rgb> goal_values, error_values;
            float s = error_scale;
            if (!(s > 0)) {
                std::vector<float> a;
                for (size_t i = 0; i < sensors.size(); ++i)
                    a.push_back(std::fabs(grey_of(at_sensors[i]) - grey_of(sensors[i].target)));
                std::sort(a.begin(), a.end());
                s = a.empty() ? 1.0f : std::max(a[size_t(0.98 * double(a.size() - 1))], 0.02f * white * 0.7f);
            }
            for (size_t i = 0; i < sensors.size(); ++i) {
                goal_values.push_back(sensors[i].target);
                error_values.push_back(error_colour((grey_of(at_sensors[i]) - grey_of(sensors[i].target)) / s));
            }
            // Goal and result share one scale (the exposure's white), so their colours compare.
            write_sensors_ply(path("sensors_goal.ply"), sensors, goal_values, white);
            wrote(path("sensors_goal.ply"));
            write_sensors_ply(path("sensors_result.ply"), sensors, at_sensors, white);
            wrote(path("sensors_result.ply"));
            write_sensors_ply(path("sensors_error.ply"), sensors, error_values, 1.0f);
            wrote(path("sensors_error.ply"));
            // The numbers themselves, for a check against another renderer at the same points.
            std::string csv = "x,y,z,nx,ny,nz,region,target,result\n";
            char line[320];
            for (size_t i = 0; i < sensors.size(); ++i) {
                const Sensor& t = sensors[i];
                std::snprintf(line, sizeof line, "%.9g,%.9g,%.9g,%.7g,%.7g,%.7g,%u,%.9g,%.9g\n", double(t.position.x),
                              double(t.position.y), double(t.position.z), double(t.normal.x), double(t.normal.y),
                              double(t.normal.z), unsigned(t.region), double(grey_of(t.target)),
                              double(grey_of(at_sensors[i])));
                csv += line;
            }
            write_file_atomic(path("sensors.csv"), csv, o.protected_inputs);
            wrote(path("sensors.csv"));
        }
    }

    void gltf_and_plots() {
        if (o.gltf) {
            GltfOptions gltf;
            gltf.luminaires = &goal.luminaires;
            write_design_gltf(path("design.gltf"), scene, design, gltf, o.protected_inputs);
            wrote(path("design.gltf"));
        }
        if (o.plots) {
            write_file_atomic(path("plot_cuts.svg"), plot_cuts_svg(design), o.protected_inputs);
            wrote(path("plot_cuts.svg"));
            write_file_atomic(path("plot_annealing.svg"), plot_annealing_svg(design), o.protected_inputs);
            wrote(path("plot_annealing.svg"));
        }
    }
};

}  // namespace

DesignOutputs write_design_outputs(const std::string& dir, const Scene& scene, const Goal& goal,
                                   const SensorSet& sensors, const LightDesign& design_in,
                                   RadianceEstimator& estimator, const DesignOutputOptions& o) {
    // Hand-made designs may leave the units out; every output must still say them.
    LightDesign design = design_in;
    if (design.goal_unit.empty()) design.goal_unit = goal.unit;
    if (design.flux_unit.empty()) design.flux_unit = flux_unit_for(design.goal_unit);
    const auto start = std::chrono::steady_clock::now();
    check_design_outputs(dir, o);
    // Everything goes into a fresh staging folder that replaces `dir` at the end: a failed or
    // killed run leaves the previous folder as it was, never a mix of two runs.
    OutputsRun run{scene, goal, sensors, std::move(design), estimator, o, ilp::core::StagedFolder(dir, o.protected_inputs), {}, {}, {}};
    for (const auto& [name, content] : o.extra_files) {
        write_file_atomic(run.path(name), content, o.protected_inputs);
        run.wrote(run.path(name));
    }
    run.unit = !run.design.goal_unit.empty() ? run.design.goal_unit : goal.unit;
    run.report();
    run.pictures_of_views();
    run.isolux_plans();
    run.sensor_files();
    run.gltf_and_plots();
    run.folder.commit(o.run_description);
    run.out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return std::move(run.out);
}

}  // namespace ilp
