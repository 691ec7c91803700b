// ilp::Session::solve(): sample, reuse or compute the matrix, then a warm start from the last
// design where nothing but targets and weights changed, checked against the last cold solve's
// quality (falling back to the cold search).
#include "ilp/session.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "ilp/column_source.hpp"
#include "ilp/error.hpp"
#include "ilp/ground_truth.hpp"
#include "ilp/scene.hpp"
#include "session/session_state.hpp"
#include "solver/warm_start.hpp"

namespace ilp {

namespace session {

namespace {

struct Fnv {
    uint64_t h = 1469598103934665603ull;
    void bytes(const void* p, size_t n) {
        const auto* b = static_cast<const unsigned char*>(p);
        for (size_t i = 0; i < n; ++i) {
            h ^= b[i];
            h *= 1099511628211ull;
        }
    }
    void vec(Vec3 v) {
        const float f[3] = {v.x, v.y, v.z};
        bytes(f, sizeof f);
    }
    void count(uint64_t n) { bytes(&n, sizeof n); }
};

}  // namespace

std::string layout_of(const SensorSet& sensors, const CandidateSet& candidates) {
    Fnv f;
    f.count(sensors.size());
    for (const Sensor& s : sensors) {
        f.vec(s.position);
        f.vec(s.normal);
    }
    f.count(candidates.size());
    for (Vec3 p : candidates.positions()) f.vec(p);
    char text[17];
    std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(f.h));
    return text;
}

std::string solve_signature(const SolveOptions& o) {
    std::ostringstream s;
    s.precision(17);
    s << o.method << ' ' << o.eps_opt << ' ' << o.eps_improv << ' ' << o.improv_patience << ' ' << o.max_lights
      << ' ' << o.exact_lights << ' ' << o.presence_threshold << ' ' << o.annealing_iterations << ' '
      << o.annealing_patience << ' ' << o.mutation_candidates << ' ' << o.refine << ' ' << o.refine_sweeps << ' '
      << o.refine_search << ' ' << o.min_light_gain << ' ' << o.bound_ratio << ' ' << o.bound_eps_improv << ' '
      << o.hld_weak_threshold << ' ' << o.seed;
    return s.str();
}

}  // namespace session

namespace {

using SessionClock = std::chrono::steady_clock;

double since(SessionClock::time_point t) {
    return std::chrono::duration<double>(SessionClock::now() - t).count();
}

// error / bound of a cold design (1 where the bound is zero: any error is then "as good").
double ratio_to_bound(const LightDesign& d) {
    return d.bound_error > 0 ? d.error / d.bound_error : 1.0;
}

bool same_bounds(const std::optional<Bounds>& a, const std::optional<Bounds>& b) {
    return a.has_value() == b.has_value() && (!a || (a->lo == b->lo && a->hi == b->hi));
}

bool same_selector(const Selector& a, const Selector& b) {
    return a.materials == b.materials && a.groups == b.groups && same_bounds(a.box, b.box) && a.facing == b.facing &&
           a.facing_tolerance_deg == b.facing_tolerance_deg && a.side == b.side;
}

template <class T>
bool same_optional(const std::optional<T>& a, const std::optional<T>& b) {
    return a.has_value() == b.has_value() && (!a || *a == *b);
}

// Whether `b` samples the same sensors as `a` (everything but region targets, weights and
// names, and the unit, is equal): a regions goal edited in its targets only. Conservative: any
// other difference (or another kind of goal) counts as a change.
bool same_sensor_layout(const Goal& a, const Goal& b) {
    if (a.kind != GoalKind::Regions || b.kind != GoalKind::Regions) return false;
    if (a.regions.size() != b.regions.size() || a.sensor_count != b.sensor_count || a.seed != b.seed ||
        a.offset != b.offset || !a.lights.empty() || !b.lights.empty() || !a.luminaires.empty() || !b.luminaires.empty())
        return false;
    for (size_t r = 0; r < a.regions.size(); ++r)
        if (!same_selector(a.regions[r].select, b.regions[r].select) || a.regions[r].sensors != b.regions[r].sensors ||
            a.regions[r].requirement.has_value() || b.regions[r].requirement.has_value())
            return false;
    const Placement &p = a.placement, &q = b.placement;
    bool mounts = p.mount.has_value() == q.mount.has_value() && (!p.mount || same_selector(*p.mount, *q.mount));
    return mounts && same_optional(p.mount_offset, q.mount_offset) && same_bounds(p.box, q.box) &&
           same_optional(p.min_distance_geometry, q.min_distance_geometry) &&
           same_optional(p.min_distance_goal, q.min_distance_goal) && same_optional(p.near_geometry, q.near_geometry) &&
           same_optional(p.outside, q.outside) && same_optional(p.keep_unreachable, q.keep_unreachable);
}

}  // namespace

Session::Session(std::shared_ptr<const Scene> scene, RadianceEstimator& estimator, SessionOptions options)
    : s_(std::make_unique<State>()) {
    if (!scene) throw Error("session: no scene");
    if (!(options.warm_tolerance >= 0 && options.warm_tolerance < 10))
        throw Error("session: warm_tolerance must lie in [0, 10), got " + std::to_string(options.warm_tolerance));
    if (!(options.warm_slack >= 0 && options.warm_slack < 100))
        throw Error("session: warm_slack must lie in [0, 100) percentage points, got " +
                    std::to_string(options.warm_slack));
    s_->scene = std::move(scene);
    s_->estimator = &estimator;
    s_->options = std::move(options);
}

Session::~Session() = default;
Session::Session(Session&&) noexcept = default;
Session& Session::operator=(Session&&) noexcept = default;

LightDesign Session::solve(const Goal& goal, const SolveOptions& options, const Progress& progress) {
    State& st = *s_;
    const auto t0 = SessionClock::now();
    if (goal.kind == GoalKind::Requirements)
        throw Error(goal.source, 0, "a session solves point-light goals; a requirements goal is solved by solve_requirements");
    if (!goal.luminaires.empty())
        throw Error(goal.source, 0, "a session solves point-light goals; a goal with luminaires is solved by solve_luminaires");
    if (options.method != "coverage")
        throw Error("session: solves with the coverage method (got " + options.method + ")");
    SessionReport report;

    // Sensors and candidates, as a cold solve makes them; after an edit of targets and weights
    // only, the last solve's with the new targets and weights (what sampling would give).
    ReachableSensors reach;
    std::optional<CandidateSet> fresh;
    std::vector<char> changed;  // per sensor: target or weight differs from the last solve's
    const bool same_layout = st.goal && st.candidates && same_sensor_layout(*st.goal, goal);
    if (same_layout) {
        reach = st.reach;
        changed.assign(reach.sensors.size(), 0);
        for (size_t i = 0; i < reach.sensors.size(); ++i) {
            Sensor& s = reach.sensors[i];
            const GoalRegion& r = goal.regions[s.region];
            changed[i] = !(s.target == r.target) || s.weight != r.weight;
            s.target = r.target;
            s.weight = r.weight;
        }
    } else {
        CandidateOptions copts = st.options.candidates;
        reach = sample_reachable_sensors(*st.scene, goal, copts, st.options.keep_unreachable);
        if (goal.kind == GoalKind::GroundTruth) {
            const Vec3 up = st.scene->up();
            apply_ground_truth(goal, *st.estimator, reach.sensors, &up);
        }
        if (reach.space.valid()) copts.space = reach.space;
        fresh = CandidateSet::build_admissible(*st.scene, reach.sensors, copts, copts.target_count);
        // Loaded from a cache: the saved targets say what changed.
        if (st.targets.size() == reach.sensors.size()) {
            changed.assign(reach.sensors.size(), 0);
            for (size_t i = 0; i < reach.sensors.size(); ++i)
                changed[i] = !(reach.sensors[i].target == st.targets[i].first) ||
                             reach.sensors[i].weight != st.targets[i].second;
        }
    }
    const CandidateSet& candidates = fresh ? *fresh : *st.candidates;
    const std::string layout = same_layout ? st.layout : session::layout_of(reach.sensors, candidates);
    const double setup_s = since(t0);
    progress.check();

    // The matrix: kept, loaded, or computed.
    const ColumnSource source(*st.estimator, reach.sensors);
    const auto t_matrix = SessionClock::now();
    if (!st.layout.empty() && st.layout == layout) {
        report.matrix_reused = true;
    } else if (!st.loaded_layout.empty() && st.loaded_layout == layout) {
        st.matrix = std::move(st.loaded);
        st.layout = layout;
        report.matrix_reused = true;
    } else {
        report.reason = st.layout.empty() && st.loaded_layout.empty()
                            ? "no contribution matrix yet"
                            : "the sensors or candidates changed: the contribution matrix is computed again";
        st.layout.clear();
        st.verified_file.clear();
        st.matrix = compute_contributions(source, candidates, st.options.contribution, progress);
        st.layout = layout;
        ++st.computations;
    }
    st.loaded = ContributionMatrix();
    st.loaded_layout.clear();
    const double matrix_s = report.matrix_reused ? 0.0 : since(t_matrix);

    // Warm where the last design was made for these sensors and candidates with these options.
    const std::string signature = session::solve_signature(options);
    const bool warm = st.options.warm_start && report.matrix_reused && st.design && st.reference_ratio > 0 &&
                      st.design_signature == signature &&
                      std::any_of(st.design->lights.begin(), st.design->lights.end(),
                                  [&](const Light& l) { return candidates.admissible(l.position); });
    if (!warm && report.matrix_reused && st.design && report.reason.empty())
        report.reason = !st.options.warm_start ? "warm start off"
                        : st.design_signature != signature ? "the solve options changed: cold search"
                                                           : "no light of the last design to start from";
    std::vector<uint32_t> bound_set = st.bound_set;
    std::optional<LightDesign> design;
    if (warm) {
        LightDesign w = solver::solve_warm(reach.sensors, candidates, st.matrix, source, st.design->lights, changed,
                                           options, progress, bound_set);
        report.warm_started = true;
        report.warm_error = w.error;
        report.accept_error = std::max((1.0 + st.options.warm_tolerance) * st.reference_ratio * w.bound_error,
                                       w.bound_error + st.options.warm_slack);
        if (w.error <= report.accept_error) {
            report.warm_kept = true;
            design = std::move(w);
        } else {
            char why[160];
            std::snprintf(why, sizeof why, "the warm design's error %.2f %% is above %.2f %% (the last cold solve's "
                          "quality at this bound): cold search", w.error, report.accept_error);
            report.reason = why;
            std::vector<uint32_t> cold_set;
            LightDesign c = solver::solve_coverage(reach.sensors, candidates, st.matrix, source, options, progress,
                                                   &cold_set);
            report.cold_error = c.error;
            st.reference_ratio = ratio_to_bound(c);
            if (c.error <= w.error) {
                design = std::move(c);
                bound_set = std::move(cold_set);
            } else {
                design = std::move(w);
            }
        }
    } else {
        bound_set.clear();
        LightDesign c = solver::solve_coverage(reach.sensors, candidates, st.matrix, source, options, progress,
                                               &bound_set);
        report.cold_error = c.error;
        st.reference_ratio = ratio_to_bound(c);
        design = std::move(c);
    }
    design->goal_unit = goal.unit;
    design->timings.insert(design->timings.begin(), {{"setup", setup_s}, {"contributions", matrix_s}});
    design->options.emplace_back("matrix_reused", report.matrix_reused ? "true" : "false");

    st.targets.clear();
    for (const Sensor& s : reach.sensors) st.targets.emplace_back(s.target, s.weight);
    st.reach = std::move(reach);
    if (fresh) st.candidates = std::move(*fresh);
    st.goal = goal;
    st.design = *design;
    st.design_signature = signature;
    st.bound_set = std::move(bound_set);
    report.seconds = since(t0);
    st.report = report;
    return std::move(*design);
}

const SessionReport& Session::last_report() const { return s_->report; }
size_t Session::matrix_computations() const { return s_->computations; }
bool Session::has_design() const { return s_->design.has_value(); }

const LightDesign& Session::last_design() const {
    if (!s_->design) throw Error("session: no design yet (solve first)");
    return *s_->design;
}

const ReachableSensors& Session::sensors() const { return s_->reach; }

const CandidateSet& Session::candidates() const {
    if (!s_->candidates) throw Error("session: no candidates yet (solve first)");
    return *s_->candidates;
}

const ContributionMatrix& Session::contributions() const {
    if (s_->layout.empty()) throw Error("session: no contribution matrix yet (solve first)");
    return s_->matrix;
}

std::string Session::layout() const { return s_->layout; }

}  // namespace ilp
