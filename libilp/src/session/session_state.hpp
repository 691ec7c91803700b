// What an ilp::Session keeps between solves (session.cpp solves with it, session_cache.cpp
// saves and loads it).
#pragma once
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ilp/candidates.hpp"
#include "ilp/contribution.hpp"
#include "ilp/design.hpp"
#include "ilp/reachability.hpp"
#include "ilp/session.hpp"

namespace ilp {

struct Session::State {
    std::shared_ptr<const Scene> scene;
    RadianceEstimator* estimator = nullptr;
    SessionOptions options;

    std::optional<Goal> goal;                // of the last solve
    std::vector<std::pair<Rgb, float>> targets;  // its sensors' targets and weights (saved)
    ReachableSensors reach;                  // of the last solve
    std::optional<CandidateSet> candidates;  // likewise
    ContributionMatrix matrix;
    std::string layout;                      // what `matrix` was computed for ("" = no matrix)
    // A loaded matrix waits here until a solve's layout matches it.
    ContributionMatrix loaded;
    std::string loaded_layout;
    // The matrix file `matrix` was read from and checked (canonical path; "" once computed here):
    // the only file save() links instead of writing.
    std::string verified_file;

    std::optional<LightDesign> design;       // the last design
    std::string design_signature;            // the solve options it was made with (session.cpp)
    std::vector<uint32_t> bound_set;         // its bound's NNLS working set
    double reference_ratio = -1;             // the last cold design's error / bound
    SessionReport report;
    size_t computations = 0;
};

namespace session {

// FNV-1a over the sensors' positions and normals and the candidates' positions, as 16 hex digits.
std::string layout_of(const SensorSet& sensors, const CandidateSet& candidates);
// Every solve option that shapes a design (all but threads), as text.
std::string solve_signature(const SolveOptions& options);

}  // namespace session

}  // namespace ilp
