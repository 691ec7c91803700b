// The interreflection (GI) stage: a design searched on direct-light contributions, made to hold
// once built. Only the chosen lights are evaluated with a global-illumination estimator (k
// lights x N_s sensors, cheap to trace with many paths); their fluxes are re-fitted by NNLS
// against those GI columns, and their positions refined against the direct columns plus each
// light's measured indirect part held fixed (indirect light varies slowly with position), then
// traced again; rounds repeat while the GI error improves.
#pragma once
#include "ilp/export.hpp"
#include <cstddef>
#include <cstdint>
#include <vector>

#include "ilp/candidates.hpp"
#include "ilp/contribution.hpp"
#include "ilp/design.hpp"
#include "ilp/estimator.hpp"
#include "ilp/progress.hpp"
#include "ilp/sensor.hpp"

namespace ilp {

class ColumnSource;

struct GiStageOptions {
    size_t max_rounds = 4;      // GI evaluations of the lights (each followed, but the last, by a refinement)
    double min_gain = 0.01;     // stop when a round improves the GI error by less than this fraction
    bool refine = true;         // refine positions between evaluations (otherwise: flux re-fit only)
    size_t refine_sweeps = 3;   // Nelder-Mead sweeps per refinement
    unsigned threads = 0;       // 0 = hardware concurrency; results do not depend on it
};

// The GI estimator's settings with which the stage evaluates the chosen lights (what `ilp solve`
// passes to its --gi-estimator, pathtrace by default): many gather paths and light-side paths
// per light, connected to the sensors (the first bounce) and to the gather paths' vertices (the
// later bounces), since only k lights x N_s sensors are traced. The defaults are the CLI's.
struct GiEvaluationSettings {
    size_t samples = 8192;      // gather paths per sensor
    size_t bounces = 2;         // diffuse bounces
    size_t light_paths = 4096;  // rays from each chosen light whose hits the sensors connect to (0: off)
    // Light-path hits each gather vertex below the last bounce connects to, per light (pathtrace's
    // light_connections: the light-side later bounces; 0: off; used only with light_paths).
    size_t light_connections = 1;
    uint64_t seed = 1;          // the solve's seed
    unsigned threads = 0;       // 0: the estimator's own default (all cores)
};

// The estimator options of those settings, in the order the CLI records them in a design's
// gi_estimator_options: samples, bounces, seed, then light_paths, light_connections (where
// light_paths is not 0) and threads where not 0. Every
// other option keeps the estimator's default (pathtrace: with light_paths its gather paths are
// neither shared among sensors nor allocated adaptively).
ILP_API EstimatorOptions gi_evaluation_options(const GiEvaluationSettings& settings);

struct GiStageReport {
    double direct_error = 0;          // % error of the input design as its estimator predicted it
    double direct_design_gi_error = 0; // % error of the input design's lights and fluxes under GI
    double gi_error = 0;               // % error of the output design under GI
    double gi_direct_ratio = 0;        // total GI / total direct irradiance of the output lights
    std::vector<double> round_errors;  // GI error after each round's re-fit
    size_t rounds = 0;
    double seconds = 0;
};

// The columns of the chosen lights: irradiance per unit flux at every sensor of the source (3 N_s
// values per light, interleaved like a matrix column), in one call, so that an estimator that
// traces paths per sensor shares them among the lights. The one place the stage evaluates lights.
ILP_API std::vector<std::vector<float>> light_columns(const ColumnSource& source, const std::vector<Vec3>& positions);

// Runs the stage on `design` (replacing its lights and error; appending the
// stage's options and timing). `direct` is the source the design was searched with (its
// contributions are `direct_contributions`), `gi` a source with interreflection; every source is
// made for `sensors`. Refinement moves lights with `gi_refine` (the same GI estimator at fewer
// paths) when given, else with `direct`; either way plus, held fixed per light, the difference of
// `gi` to it at the round's start positions. Throws ilp::Error on bad options, sizes, or a source
// made for other sensors.
ILP_API GiStageReport interreflection_stage(const SensorSet& sensors, const CandidateSet& candidates,
                                    const ContributionMatrix& direct_contributions, const ColumnSource& direct,
                                    const ColumnSource& gi, const GiStageOptions& options, LightDesign& design,
                                    const Progress& progress = {}, const ColumnSource* gi_refine = nullptr);

// The stage for a design of luminaires (solve_luminaires): the chosen lights traced with `gi`
// through their profiles and aims, their fluxes re-fitted within 0 <= flux <= flux_max of their
// type; a light that ends below its type's flux_min (or at 0) is switched off and the rest
// re-fitted. Positions stay where the luminaire solve put them, on their mounts (no refinement
// under GI yet). `direct` is the estimator the design was searched with (for the reported
// direct error and GI/direct ratio). Updates the lights' flux, dimming and watts, the schedule,
// installed_watts and watts_per_m2 (rescaled), and the design's error (GI). One round:
// report.rounds == 1.
ILP_API GiStageReport interreflection_stage_luminaires(const SensorSet& sensors, const std::vector<struct Luminaire>& luminaires,
                                               const ColumnSource& direct, const ColumnSource& gi, LightDesign& design,
                                               const Progress& progress = {});

}  // namespace ilp
