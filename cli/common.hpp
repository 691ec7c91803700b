// Option groups and wiring shared by the subcommands: each subcommand adds the groups it needs,
// so a flag means the same thing everywhere.
#pragma once
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <boost/program_options.hpp>

#include "count_option.hpp"
#include "ilp/candidates.hpp"
#include "ilp/design.hpp"
#include "ilp/reachability.hpp"
#include "ilp/estimator.hpp"
#include "ilp/goal.hpp"
#include "ilp/progress.hpp"
#include "ilp/scene.hpp"
#include "ilp/sensor.hpp"

namespace ilp::cli {

namespace po = boost::program_options;

struct SceneArgs {
    std::string path;
    float scale = 1.0f;
    std::string up = "y";
};
void add_scene_options(po::options_description& desc, SceneArgs& args);
Scene load_scene(const SceneArgs& args);

struct GoalArgs {
    std::string path;
    int sensors = 0;       // 0: as the goal file says
    long long seed = -1;   // -1: as the goal file says
};
void add_goal_options(po::options_description& desc, GoalArgs& args);
Goal load_goal(const GoalArgs& args);

struct EstimatorArgs {
    std::string name = "direct";
    std::vector<std::string> options;       // key=value
    std::vector<std::string> plugin_paths;  // --plugin-path, searched before ILP_PLUGIN_PATH
};
void add_estimator_options(po::options_description& desc, EstimatorArgs& args);
std::unique_ptr<PluginRegistry> make_registry(const EstimatorArgs& args);
std::unique_ptr<RadianceEstimator> make_estimator(const EstimatorArgs& args,
                                                  const PluginRegistry& registry);
// The GI estimator's options for pictures: the same, with few paths per pixel (kPicturePaths)
// and no light paths (nor the light connections that need them).
constexpr int kPicturePaths = 8;
EstimatorArgs gi_picture_args(const EstimatorArgs& gi);

struct CandidateArgs {
    float cell_size = 0;
    Count<size_t> count{20000};
    std::vector<float> box;        // 6 numbers: min xyz, max xyz
    float min_distance_geometry = 0.05f;
    float min_distance_goal = 0.5f;
    float near_geometry = 0;
    std::vector<std::string> mount_materials;
    std::vector<std::string> mount_groups;
    std::string mount_facing;      // "down" for ceilings, etc.
    float mount_offset = 0.05f;
    bool no_mount = false;         // ignore the goal file's mount
    bool allow_outside = false;
    bool keep_unreachable = false;
};
void add_candidate_options(po::options_description& desc, CandidateArgs& args);
// The candidate options of a run: the defaults, then the goal file's placement, then every
// option the command line gives explicitly.
CandidateOptions candidate_options(const CandidateArgs& args, const po::variables_map& vm, const Goal& goal);
bool keep_unreachable(const CandidateArgs& args, const Goal& goal);

// Parses `args` against `desc` (+ positional names). Returns std::nullopt after printing help
// when --help was given. Throws UsageError for unknown options or missing required ones.
std::optional<po::variables_map> parse_command_line(const std::vector<std::string>& args,
                                                    po::options_description& desc,
                                                    const std::string& usage,
                                                    const po::positional_options_description* positional = nullptr);

// Every file a run reads, for the checks that no output replaces one: `named` (scene, goal,
// design paths as given), then the scene's material libraries and every plugin file the
// registry opened or looked at, once those are known.
std::vector<std::string> run_inputs(const std::vector<std::string>& named, const Scene* scene = nullptr,
                                    const PluginRegistry* registry = nullptr);

// --memory-budget in GiB -> bytes; a usage error unless positive and finite; huge values mean
// "no limit" (SIZE_MAX), never an overflowed conversion.
size_t memory_budget_bytes(double gib);

// A number as the design's options record it: enough digits to read back the same float.
std::string option_number(double v);

// "WIDTHxHEIGHT" (each 1..16384) into w and h; a UsageError naming `option` otherwise.
void parse_picture_size(const std::string& text, const std::string& option, int& w, int& h);

// A progress bar on stderr (redrawn in place on a terminal, a line per 10% otherwise).
Progress progress_bar();

// Scene + goal -> sensors where light can arrive (ilp/reachability.hpp), with ground-truth
// targets evaluated by `estimator` when needed.
ReachableSensors make_sensors(const Scene& scene, const Goal& goal, RadianceEstimator* estimator,
                              const CandidateOptions& options, bool keep_unreachable);
// The per-region sampling figures (unreachable share) in the design, for its report.
void record_reachability(LightDesign& design, const ReachableSensors& reach);

}  // namespace ilp::cli
