#include "common.hpp"

#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <iostream>
#include <limits>
#include <mutex>
#include <sstream>

#include <unistd.h>

#include "command.hpp"
#include "ilp/error.hpp"
#include "ilp/ground_truth.hpp"

namespace ilp::cli {

void add_scene_options(po::options_description& desc, SceneArgs& args) {
    desc.add_options()
        ("scene", po::value(&args.path)->required(), "scene file (OBJ+MTL, PLY, OFF, STL)")
        ("scale", po::value(&args.scale)->default_value(1.0f, "1"), "multiply scene coordinates (e.g. 0.01 for cm)")
        ("up", po::value(&args.up)->default_value("y"), "up axis of the scene file: x, y, z, -x, -y, -z");
}

Scene load_scene(const SceneArgs& args) {
    SceneOptions o;
    if (!(args.scale > 0) || !std::isfinite(args.scale))
        throw UsageError("--scale must be a positive number");
    o.scale = args.scale;
    try {
        o.up = parse_up_axis(args.up);
    } catch (const Error& e) {
        throw UsageError(std::string("--up: ") + e.what());
    }
    return Scene::load(args.path, o);
}

void add_goal_options(po::options_description& desc, GoalArgs& args) {
    desc.add_options()
        ("goal", po::value(&args.path)->required(), "goal file (JSON, see README)")
        ("sensors", po::value(&args.sensors)->default_value(0), "number of sensors (0: as the goal file says)")
        ("sensor-seed", po::value(&args.seed)->default_value(-1), "sensor sampling seed (-1: as the goal file says)");
}

Goal load_goal(const GoalArgs& args) {
    Goal g = Goal::load(args.path);
    if (args.sensors < 0 || args.sensors > Goal::kMaxSensors)
        throw UsageError("--sensors must lie in 0 .. " + std::to_string(Goal::kMaxSensors) + " (0: as the goal file says)");
    if (args.seed < -1) throw UsageError("--sensor-seed must be >= 0 (or -1: as the goal file says)");
    if (args.sensors > 0) g.sensor_count = args.sensors;
    if (args.seed >= 0) g.seed = static_cast<uint64_t>(args.seed);
    return g;
}

void add_estimator_options(po::options_description& desc, EstimatorArgs& args) {
    desc.add_options()
        ("estimator", po::value(&args.name)->default_value("direct"), "estimator plugin by name (see: ilp estimators)")
        ("estimator-option", po::value(&args.options)->composing(), "key=value passed to the estimator (repeatable)")
        ("plugin-path", po::value(&args.plugin_paths)->composing(), "extra plugin file or folder (repeatable)");
}

std::unique_ptr<PluginRegistry> make_registry(const EstimatorArgs& args) {
    return std::make_unique<PluginRegistry>(args.plugin_paths);
}

EstimatorArgs gi_picture_args(const EstimatorArgs& gi) {
    EstimatorArgs p = gi;
    p.options.clear();
    for (const std::string& o : gi.options)
        if (o.rfind("samples=", 0) != 0 && o.rfind("light_paths=", 0) != 0 && o.rfind("light_connections=", 0) != 0)
            p.options.push_back(o);
    p.options.push_back("samples=" + std::to_string(kPicturePaths));
    return p;
}

std::unique_ptr<RadianceEstimator> make_estimator(const EstimatorArgs& args,
                                                  const PluginRegistry& registry) {
    EstimatorOptions options;
    for (const auto& text : args.options) {
        try {
            options.push_back(parse_estimator_option(text));
        } catch (const Error& e) {
            throw UsageError(std::string("--estimator-option: ") + e.what());
        }
    }
    return registry.create(args.name, options);
}

void add_candidate_options(po::options_description& desc, CandidateArgs& args) {
    desc.add_options()
        ("cell-size", po::value(&args.cell_size)->default_value(0.0f, "0"), "candidate grid spacing in scene units (0: from --candidates)")
        ("candidates", po::value(&args.count)->default_value(Count<size_t>{20000}, "20000"), "wanted number of candidates after filtering (the grid grows until about this many survive, within 5 %)")
        ("box", po::value(&args.box)->multitoken()->composing(), "candidate domain: minx miny minz maxx maxy maxz")
        ("min-distance-geometry", po::value(&args.min_distance_geometry)->default_value(0.05f, "0.05"), "drop candidates closer than this to any surface")
        ("min-distance-goal", po::value(&args.min_distance_goal)->default_value(0.5f, "0.5"), "drop candidates closer than this to any sensor")
        ("near-geometry", po::value(&args.near_geometry)->default_value(0.0f, "0"), "keep only candidates within this distance of geometry (0: off)")
        ("mount-material", po::value(&args.mount_materials)->composing(), "mount lights on surfaces of this material (repeatable)")
        ("mount-group", po::value(&args.mount_groups)->composing(), "mount lights on surfaces of this group (repeatable)")
        ("mount-facing", po::value(&args.mount_facing), "mount only on surfaces facing this way, e.g. down (ceilings)")
        ("mount-offset", po::value(&args.mount_offset)->default_value(0.05f, "0.05"), "distance of mounted lights from their surface")
        ("no-mount", po::bool_switch(&args.no_mount), "ignore the goal file's mount: lights anywhere in the admissible air")
        ("allow-outside", po::bool_switch(&args.allow_outside), "let lights into the air outside the building")
        ("keep-unreachable", po::bool_switch(&args.keep_unreachable),
         "keep sensors that no light can reach (inside closed objects) instead of drawing others");
}

CandidateOptions candidate_options(const CandidateArgs& args, const po::variables_map& vm, const Goal& goal) {
    auto given = [&](const char* name) { return vm.count(name) && !vm[name].defaulted(); };
    CandidateOptions o = apply_placement(CandidateOptions{}, goal.placement);
    if (args.cell_size < 0 || !std::isfinite(args.cell_size)) throw UsageError("--cell-size must be >= 0");
    if (args.cell_size == 0 && args.count.value == 0) throw UsageError("--candidates must be > 0");
    o.cell_size = args.cell_size;
    o.target_count = args.count.value;
    if (!args.box.empty()) {
        if (args.box.size() != 6) throw UsageError("--box needs 6 numbers: minx miny minz maxx maxy maxz");
        Bounds b;
        b.extend({args.box[0], args.box[1], args.box[2]});
        b.extend({args.box[3], args.box[4], args.box[5]});
        o.box = b;
    }
    if (given("min-distance-geometry")) o.min_distance_geometry = args.min_distance_geometry;
    if (given("min-distance-goal")) o.min_distance_goal = args.min_distance_goal;
    if (given("near-geometry")) o.near_geometry = args.near_geometry;
    if (args.no_mount) o.mounting.reset();
    if (!args.mount_materials.empty() || !args.mount_groups.empty() || !args.mount_facing.empty()) {
        Selector s;
        s.materials = args.mount_materials;
        s.groups = args.mount_groups;
        s.facing = args.mount_facing;
        o.mounting = s;
    }
    if (given("mount-offset")) o.mounting_offset = args.mount_offset;
    if (args.allow_outside) o.space_options.outside_allowed = true;
    if (o.near_geometry > 0 && o.mounting)
        throw UsageError(given("near-geometry") ? "--near-geometry and a mount (--mount-* or the goal's placement) "
                                                  "contradict each other: choose one (--no-mount drops the goal's)"
                                                : "--mount-* and the goal's placement.near_geometry contradict each other");
    return o;
}

bool keep_unreachable(const CandidateArgs& args, const Goal& goal) {
    return args.keep_unreachable || goal.placement.keep_unreachable.value_or(false);
}

// Boost reads "-32" after `--box -8 11.5` as an option. For options that take several values,
// the numbers that follow (negative ones included) are rewritten as `--box=-32`, so the natural
// spelling `--box -8 11.5 -32 10 17 14` works.
static std::vector<std::string> negative_numbers_attached(const std::vector<std::string>& args,
                                                          const po::options_description& desc) {
    auto is_number = [](const std::string& t) {
        if (t.empty()) return false;
        char* end = nullptr;
        std::strtod(t.c_str(), &end);
        return end == t.c_str() + t.size();
    };
    std::vector<std::string> out;
    for (size_t i = 0; i < args.size(); ++i) {
        out.push_back(args[i]);
        if (args[i].size() < 3 || args[i].compare(0, 2, "--") != 0 || args[i].find('=') != std::string::npos) continue;
        const po::option_description* d = desc.find_nothrow(args[i].substr(2), false);
        if (!d || d->semantic()->max_tokens() <= 1) continue;
        out.pop_back();
        size_t j = i + 1;
        for (; j < args.size() && is_number(args[j]); ++j) out.push_back(args[i] + "=" + args[j]);
        if (j == i + 1) out.push_back(args[i]);  // no numbers: let boost say what is missing
        i = j - 1;
    }
    return out;
}

std::optional<po::variables_map> parse_command_line(const std::vector<std::string>& args,
                                                    po::options_description& desc,
                                                    const std::string& usage,
                                                    const po::positional_options_description* positional) {
    desc.add_options()("help,h", "show this help");
    po::variables_map vm;
    po::command_line_parser parser(negative_numbers_attached(args, desc));
    parser.options(desc);
    if (positional) parser.positional(*positional);
    po::store(parser.run(), vm);
    if (vm.count("help")) {
        std::cout << "usage: " << usage << "\n\n" << desc << "\n";
        return std::nullopt;
    }
    po::notify(vm);
    return vm;
}

std::vector<std::string> run_inputs(const std::vector<std::string>& named, const Scene* scene,
                                    const PluginRegistry* registry) {
    std::vector<std::string> out = named;
    if (scene)
        for (const auto& f : scene->input_files()) out.push_back(f);
    if (registry)
        for (const auto& r : registry->records()) out.push_back(r.path);
    return out;
}

size_t memory_budget_bytes(double gib) {
    if (!(gib > 0) || !std::isfinite(gib)) throw UsageError("--memory-budget must be a positive number of GiB");
    const double bytes = gib * double(size_t(1) << 30);
    if (bytes >= double(std::numeric_limits<size_t>::max())) return std::numeric_limits<size_t>::max();
    return std::max<size_t>(1, static_cast<size_t>(bytes));
}

std::string option_number(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    return buf;
}

Progress progress_bar() {
    Progress p;
    const bool tty = isatty(fileno(stderr));
    auto state = std::make_shared<std::pair<std::string, int>>("", -1);
    auto mutex = std::make_shared<std::mutex>();
    p.callback = [tty, state, mutex](const std::string& stage, double fraction) {
        std::lock_guard<std::mutex> lock(*mutex);
        int percent = static_cast<int>(std::floor(fraction * 100.0));
        if (stage != state->first) {
            if (tty && state->second >= 0 && state->second < 100) std::fputc('\n', stderr);
            state->first = stage;
            state->second = -1;
        }
        int step = tty ? 1 : 10;
        if (percent / step == state->second / step && percent != 100) return true;
        if (percent == state->second) return true;
        state->second = percent;
        if (tty) {
            int filled = percent * 30 / 100;
            std::fprintf(stderr, "\r%-22s [%.*s%*s] %3d%%", stage.c_str(), filled,
                         "##############################", 30 - filled, "", percent);
            if (percent >= 100) std::fputc('\n', stderr);
        } else {
            std::fprintf(stderr, "%s: %d%%\n", stage.c_str(), percent);
        }
        std::fflush(stderr);
        return true;
    };
    return p;
}

ReachableSensors make_sensors(const Scene& scene, const Goal& goal, RadianceEstimator* estimator,
                              const CandidateOptions& options, bool keep) {
    ReachableSensors reach = sample_reachable_sensors(scene, goal, options, keep);
    for (size_t r = 0; r < goal.regions.size() && r < reach.sampling.regions.size(); ++r) {
        const RegionSampling& rs = reach.sampling.regions[r];
        if (rs.unreachable == 0) continue;
        const bool lit = (goal.kind != GoalKind::Regions && goal.kind != GoalKind::Requirements) || goal.regions[r].target.r > 0 ||
                         goal.regions[r].target.g > 0 || goal.regions[r].target.b > 0;
        std::fprintf(stderr, "%s: %.1f %% of its area faces no admissible air (inside closed objects)%s\n",
                     goal.regions[r].name.c_str(), 100.0 * rs.unreachable_fraction(),
                     reach.kept_unreachable ? "; those sensors are kept" : "; sensors drawn elsewhere");
        if (rs.sensors == 0 && lit)
            throw Error(goal.source, 0,
                        goal.regions[r].name + ": no light can reach any of this region (every point drawn faces "
                        "the inside of a closed object); fix the region, or pass --keep-unreachable");
    }
    if (goal.kind == GoalKind::GroundTruth) {
        if (!estimator) throw Error(goal.source, 0, "a ground-truth goal needs an estimator");
        const Vec3 up = scene.up();
        apply_ground_truth(goal, *estimator, reach.sensors, &up);
    }
    return reach;
}

void record_reachability(LightDesign& design, const ReachableSensors& reach) {
    const auto& rs = reach.sampling.regions;
    if (design.regions.size() < rs.size()) design.regions.resize(rs.size());
    for (size_t r = 0; r < rs.size(); ++r) {
        design.regions[r].region = uint32_t(r);
        design.regions[r].unreachable_fraction = rs[r].unreachable_fraction();
    }
}

void parse_picture_size(const std::string& text, const std::string& option, int& w, int& h) {
    const size_t x = text.find_first_of("xX");
    try {
        if (x == std::string::npos) throw std::invalid_argument(text);
        size_t a = 0, b = 0;
        w = std::stoi(text.substr(0, x), &a);
        h = std::stoi(text.substr(x + 1), &b);
        if (a != x || b != text.size() - x - 1 || w <= 0 || h <= 0 || w > 16384 || h > 16384)
            throw std::invalid_argument(text);
    } catch (const std::exception&) {
        throw UsageError(option + " must be WIDTHxHEIGHT with each between 1 and 16384, e.g. 640x480 (got '" + text + "')");
    }
}

}  // namespace ilp::cli
