// A session: interactive edits of a goal. It keeps what a solve computes once for a scene —
// the sensors, the candidates and their contribution matrix — and the last design, so that a
// re-solve after an edit that leaves the sensors where they were (a region's target or weight
// changed, a region switched off by a zero target) reuses the matrix (no estimator call for it)
// and starts from the previous design: the previous lights with their fluxes re-fitted, then the
// cold solve's continuous refinement and its prune / grow / relocate search on refined errors
// (no light tree, no cut search). A warm design is kept only while it is about as good, relative
// to the bound (the NNLS optimum over every candidate), as the last cold solve was; otherwise
// the cold search runs and the better design is kept. An edit that moves sensors (another
// region, sensor count or seed) or candidates (placement) recomputes the matrix.
//
// save() and load() keep the same state in a folder between runs (`ilp solve --cache DIR`): a
// manifest with the host's fingerprint of the inputs, the matrix in a binary file with a
// checked header, and the last design.
//
// Point-light goals (regions, painted, ground truth) with the coverage method; the session
// refuses luminaire and requirements goals and the baselines. Like the estimator it holds, a
// session is used from one thread at a time; the estimator must outlive it.
#pragma once
#include "ilp/export.hpp"
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "ilp/candidates.hpp"
#include "ilp/contribution.hpp"
#include "ilp/design.hpp"
#include "ilp/estimator.hpp"
#include "ilp/goal.hpp"
#include "ilp/progress.hpp"
#include "ilp/reachability.hpp"
#include "ilp/sensor.hpp"
#include "ilp/solver.hpp"

namespace ilp {

class Scene;

struct SessionOptions {
    CandidateOptions candidates;       // the placement in force (the goal's, then the host's)
    ContributionOptions contribution;
    bool keep_unreachable = false;     // sample_reachable_sensors
    bool warm_start = true;            // false: every solve runs the cold search (the matrix is still reused)
    // A warm design is kept when its error is at most (1 + warm_tolerance) x the last cold
    // solve's error / bound ratio x this goal's bound, or within warm_slack percentage points of
    // the bound; otherwise the cold search runs.
    double warm_tolerance = 0.1;
    double warm_slack = 0.5;
};

// How the last solve() went.
struct SessionReport {
    bool matrix_reused = false;   // the contribution matrix was kept (or loaded), not computed
    bool warm_started = false;    // a warm design was tried
    bool warm_kept = false;       // ... and kept (false: the cold search ran after it)
    double warm_error = -1;       // % error of the warm design, when tried
    double cold_error = -1;       // % error of the cold search, when it ran
    double accept_error = -1;     // the warm design's acceptance threshold (%), when tried
    std::string reason;           // why the matrix was computed or the cold search ran ("" when neither)
    double seconds = 0;           // the whole solve(), sampling included
};

class ILP_API Session {
public:
    Session(std::shared_ptr<const Scene> scene, RadianceEstimator& estimator, SessionOptions options = {});
    ~Session();
    Session(Session&&) noexcept;
    Session& operator=(Session&&) noexcept;
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;

    // Samples the goal's sensors (sample_reachable_sensors with the session's placement; a
    // ground-truth goal's targets through the estimator), reuses or builds the candidates and
    // the matrix, and solves: warm from the last design where the sensors, the candidates and the
    // solve options (but threads) are unchanged, else cold. The design is what ilp::solve()
    // returns for these inputs (plus "warm_start" in its options when the warm design was kept;
    // its cut list is then empty) and becomes the session's last design. Throws ilp::Error as
    // sample_reachable_sensors, CandidateSet::build_admissible, compute_contributions and
    // solve() do, and for a luminaire or requirements goal or a baseline method.
    LightDesign solve(const Goal& goal, const SolveOptions& options = {}, const Progress& progress = {});

    const SessionReport& last_report() const;
    size_t matrix_computations() const;        // how often this session computed the matrix
    bool has_design() const;
    const LightDesign& last_design() const;    // throws ilp::Error before the first solve
    const ReachableSensors& sensors() const;   // of the last solve (empty before)
    const CandidateSet& candidates() const;    // throws ilp::Error before the first solve
    const ContributionMatrix& contributions() const;  // likewise
    // A fingerprint of the sensors' positions and normals and the candidates' positions (hex):
    // what the matrix was computed for.
    std::string layout() const;

    // Writes the state (matrix, layout, last design, the bound's working set, the solve options
    // the design was made with) into `dir`, replaced as a whole: staged beside it, then put in
    // place (a folder holding anything but a previous cache is refused). `fingerprint` is the
    // host's description of every input that determines the sensors, candidates and matrix (scene
    // file bytes, estimator and its settings, placement, ...), compared by load(). Throws
    // ilp::Error before the first solve, or when the folder cannot be written.
    void save(const std::string& dir, const std::vector<std::pair<std::string, std::string>>& fingerprint,
              const std::vector<std::string>& protected_inputs = {}) const;
    // Reads a state that save() wrote: the next solve() uses its matrix when the sensors and
    // candidates come out with the saved layout, and starts from its design. Returns false (and
    // sets `why`) when `dir` holds no cache or its fingerprint differs (key by key: `why` names
    // the first that differs); throws ilp::Error naming the file when a file is unreadable,
    // truncated, of another format version, or inconsistent with the manifest.
    bool load(const std::string& dir, const std::vector<std::pair<std::string, std::string>>& fingerprint,
              std::string* why = nullptr);

private:
    struct State;
    std::unique_ptr<State> s_;
};

}  // namespace ilp
