#include "solver/continuous_search.hpp"

#include <algorithm>
#include <cmath>
#include <utility>

#include "solver/kernels.hpp"

namespace ilp::solver {

namespace {

// y - sum_l a_l c_l, interleaved, accumulated in double.
std::vector<float> residual_of(const LeastSquaresSystem& sys, const PlacedLights& lights, const std::vector<Rgb3>& a) {
    const size_t n3 = sys.n3();
    std::vector<float> r(n3);
    const std::vector<float>& y = sys.target();
    for (size_t e = 0; e < n3; ++e) {
        double v = y[e];
        for (size_t l = 0; l < lights.size(); ++l) v -= a[l][e % 3] * double(lights.column[l][e]);
        r[e] = float(v);
    }
    return r;
}

// Grid candidates still in use (sorted), so a complement query does not return them again.
std::vector<uint32_t> on_grid(const PlacedLights& lights) {
    std::vector<uint32_t> out;
    for (int64_t c : lights.candidate)
        if (c >= 0) out.push_back(uint32_t(c));
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    return out;
}

PlacedLights without(PlacedLights lights, size_t l) {
    lights.erase(l);
    return lights;
}

double weighted_dot(const LeastSquaresSystem& sys, const std::vector<float>& a, const std::vector<float>& b) {
    double g[3];
    dot3d(a.data(), b.data(), sys.weights3().data(), sys.n3(), g);
    return g[0] + g[1] + g[2];
}

// The lights of trial configuration `p` that its refinement moves: the ones it added (`added`)
// and the `cap` others whose contributions overlap the changed columns most (largest weighted
// cosine, > 0). Empty (= all) when there are no more lights than that anyway. A light that
// shares no sensor with the change is not worth moving for it, and at 50 lights refining every
// light in every trial made the continuous search quadratic in the light count.
std::vector<size_t> near_change(const LeastSquaresSystem& sys, const PlacedLights& p,
                                const std::vector<const std::vector<float>*>& changed, std::vector<size_t> added,
                                size_t cap) {
    const size_t k = p.size();
    if (cap == 0 || k <= cap + added.size()) return {};
    std::vector<double> changed_norm;
    for (const std::vector<float>* c : changed) changed_norm.push_back(std::sqrt(weighted_dot(sys, *c, *c)));
    std::vector<std::pair<double, size_t>> overlap;
    for (size_t l = 0; l < k; ++l) {
        if (std::find(added.begin(), added.end(), l) != added.end()) continue;
        const double nl = std::sqrt(weighted_dot(sys, p.column[l], p.column[l]));
        double best = 0;
        for (size_t c = 0; c < changed.size(); ++c)
            if (nl > 0 && changed_norm[c] > 0)
                best = std::max(best, weighted_dot(sys, *changed[c], p.column[l]) / (nl * changed_norm[c]));
        if (best > 0) overlap.emplace_back(best, l);
    }
    std::stable_sort(overlap.begin(), overlap.end(), [](const auto& x, const auto& y) { return x.first > y.first; });
    for (size_t r = 0; r < overlap.size() && r < cap; ++r) added.push_back(overlap[r].second);
    std::sort(added.begin(), added.end());
    return added;
}

// One run of the search: the moves (prune, grow, the patience chain, relocations and swaps)
// tried on the current refined design, each judged by one rule.
class ContinuousSearch {
public:
    ContinuousSearch(LeastSquaresSystem& system, const ComplementSearch& search, const CandidateSet& candidates,
                     const ColumnSource& source, const ContinuousSearchOptions& options, const Progress& progress,
                     RefineResult start)
        : system_(system), search_(search), candidates_(candidates), source_(source), options_(options),
          progress_(progress) {
        out.refined = std::move(start);
        budget_ = options.max_trials > 0 ? options.max_trials : 4 * out.refined.placed.size() + 16;
        best_seen_ = out.refined.error;
    }

    ContinuousSearchResult run() {
        RefineResult& cur = out.refined;
        if (cur.placed.size() == 0) return std::move(out);
        while (out.trials < budget_) {
            k_ = cur.placed.size();
            changed_ = false;
            // Below min_gain no light can earn its place, and a relocation has nothing left to win.
            can_gain_ = cur.error >= options_.min_gain;
            prune();
            grow();
            grow_chain();
            drop_from_grown();
            refill_pruned();
            swaps();
            if (!changed_) break;
        }
        if (changed_any_) {
            RefineResult f = refine_placed(system_, candidates_, source_, cur.placed, options_.final_refine);
            if (f.error <= cur.error) cur = std::move(f);
        }
        return std::move(out);
    }

private:
    std::vector<float> grid_light(uint32_t j) const {
        return std::vector<float>(system_.column(j), system_.column(j) + system_.n3());
    }

    // The grid candidates to add to `lights`: the `screen` best complements of the residual
    // (cosine to its positive part, as in the tree), re-ranked by the error they actually give
    // when added (NNLS, no estimator call), best `keep` returned. The cosine alone favours
    // candidates close to the goal surface that match one local peak of a refined residual.
    std::vector<uint32_t> additions(const PlacedLights& lights, const std::vector<Rgb3>& flux, size_t keep) const {
        std::vector<std::pair<double, uint32_t>> ranked;
        PlacedLights more = lights;
        std::vector<Rgb3> a;
        for (uint32_t j : search_.query(residual_of(system_, lights, flux), std::max(keep, options_.screen), on_grid(lights))) {
            more.add(candidates_.positions()[j], j, grid_light(j));
            ranked.emplace_back(fit_placed(system_, more, a), j);
            more.erase(more.size() - 1);
        }
        std::stable_sort(ranked.begin(), ranked.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
        std::vector<uint32_t> picked;
        for (size_t r = 0; r < ranked.size() && r < keep; ++r) picked.push_back(ranked[r].second);
        return picked;
    }

    // A trial refines `p`, moving the lights it added (indices) and those near the changed columns.
    RefineResult trial(PlacedLights p, const std::vector<const std::vector<float>*>& changed, std::vector<size_t> added) {
        ++out.trials;
        progress_.report("refine", std::min(1.0, double(out.trials) / double(budget_)));
        RefineOptions ro = options_.trial;
        ro.movable = near_change(system_, p, changed, std::move(added), options_.trial_neighbours);
        RefineResult t = refine_placed(system_, candidates_, source_, std::move(p), ro);
        out.estimator_calls += t.estimator_calls;
        return t;
    }

    void accept(RefineResult t, size_t& counter) {
        out.refined = std::move(t);
        // Prunes are measured against the best error reached, so a chain of them cannot drift up
        // by more than min_gain in all.
        best_seen_ = std::min(best_seen_, out.refined.error);
        ++counter;
        changed_ = changed_any_ = true;
    }

    // One rule for every trial, by the light count it ended with (a trial's refinement may drop a
    // light that became negligible): fewer lights must cost at most min_gain against the best
    // error reached, as many must gain 1 % and min_gain, more must gain eps_improv and min_gain
    // per step of the traversal's rule.
    bool judge(RefineResult& t) {
        const RefineResult& cur = out.refined;
        const size_t n = t.placed.size(), k = k_;
        const double gain = cur.error - t.error;
        if (n < k) {
            if (options_.fixed_count || t.error > best_seen_ + options_.min_gain) return false;
            accept(std::move(t), out.pruned);
        } else if (n == k) {
            if (!(t.error < cur.error * (1 - options_.min_relocation_gain) && gain >= options_.min_gain)) return false;
            accept(std::move(t), out.relocated);
        } else {
            const double eps = options_.target_error > 0 && cur.error > options_.target_error
                                   ? std::min(options_.eps_improv, options_.eps_improv_above_target)
                                   : options_.eps_improv;
            if (options_.fixed_count || !(t.error <= (1 - eps) * cur.error && gain >= options_.min_gain)) return false;
            out.grown += n - k - 1;
            accept(std::move(t), out.grown);
        }
        return true;
    }

    // Prune the least needed light. The refined k - 1 trial is kept: refilling its hole later is
    // a relocation too.
    void prune() {
        have_pruned_ = false;
        const RefineResult& cur = out.refined;
        if (!(k_ > 1 && (!options_.fixed_count || can_gain_))) return;
        const std::vector<double> removal = removal_errors(system_, cur.placed);
        std::vector<size_t> order(k_);
        for (size_t l = 0; l < k_; ++l) order[l] = l;
        std::stable_sort(order.begin(), order.end(), [&](size_t p, size_t q) { return removal[p] < removal[q]; });
        RefineResult t = trial(without(cur.placed, order[0]), {&cur.placed.column[order[0]]}, {});
        if (!judge(t) && t.placed.size() < k_) {
            pruned_ = std::move(t);
            have_pruned_ = true;
        }
    }

    // Grow. The best k + 1 trial is kept even when it does not earn its light: dropping its least
    // needed light then is a relocation (add where light is missing, refine, drop what became
    // redundant), the one move that also fixes a light in the wrong room.
    void grow() {
        have_grown_ = false;
        const RefineResult& cur = out.refined;
        if (!(!changed_ && can_gain_ && (options_.max_lights == 0 || k_ < options_.max_lights))) return;
        const std::vector<uint32_t> top = additions(cur.placed, cur.flux, options_.complements);
        for (size_t g = 0; g < top.size() && g < (options_.fixed_count ? 1 : top.size()); ++g) {
            if (out.trials >= budget_) break;
            PlacedLights p = out.refined.placed;
            p.add(candidates_.positions()[top[g]], top[g], grid_light(top[g]));
            const std::vector<float> col = p.column.back();
            RefineResult t = trial(std::move(p), {&col}, {k_});
            if (judge(t)) break;
            if (t.placed.size() > k_ && (!have_grown_ || t.error < grown_.error)) {
                grown_ = std::move(t);
                have_grown_ = true;
            }
        }
    }

    // Patience, as in the traversal: one more light that does not pay may still open the way for
    // the next; k + 2 (+ ...) lights are held to the same rule against k.
    void grow_chain() {
        if (!(!changed_ && !options_.fixed_count && have_grown_)) return;
        RefineResult chain = grown_;
        for (size_t extra = 2; extra <= options_.patience && out.trials < budget_; ++extra) {
            if (options_.max_lights > 0 && chain.placed.size() >= options_.max_lights) break;
            const std::vector<uint32_t> top = additions(chain.placed, chain.flux, 1);
            if (top.empty()) break;
            PlacedLights p = chain.placed;
            p.add(candidates_.positions()[top[0]], top[0], grid_light(top[0]));
            const std::vector<float> col = p.column.back();
            const size_t at = p.size() - 1;
            chain = trial(std::move(p), {&col}, {at});
            if (chain.placed.size() <= k_) break;
            RefineResult candidate = chain;
            if (judge(candidate)) break;
        }
    }

    // The kept k + 1 trial less its least needed light.
    void drop_from_grown() {
        if (!(!changed_ && have_grown_ && grown_.placed.size() > k_ && out.trials < budget_)) return;
        const std::vector<double> drop = removal_errors(system_, grown_.placed);
        const size_t l = size_t(std::min_element(drop.begin(), drop.end()) - drop.begin());
        RefineResult t = trial(without(grown_.placed, l), {&grown_.placed.column[l]}, {});
        judge(t);
    }

    // The kept k - 1 trial with its hole refilled where light is missing most.
    void refill_pruned() {
        if (!(!changed_ && can_gain_ && have_pruned_ && pruned_.placed.size() < k_ && out.trials < budget_)) return;
        const std::vector<uint32_t> top = additions(pruned_.placed, pruned_.flux, 1);
        if (top.empty()) return;
        PlacedLights p = pruned_.placed;
        p.add(candidates_.positions()[top[0]], top[0], grid_light(top[0]));
        const std::vector<float> col = p.column.back();
        const size_t at = p.size() - 1;
        RefineResult t = trial(std::move(p), {&col}, {at});
        judge(t);
    }

    // Every light's best swaps, ranked by the error they give before any refinement (the other
    // lights stay where they are, so this costs no estimator call); only the most promising are
    // refined.
    void swaps() {
        if (!(!changed_ && can_gain_ && out.trials < budget_)) return;
        const RefineResult& cur = out.refined;
        const size_t k = k_;
        struct Swap {
            double predicted;
            size_t light;
            uint32_t candidate;
        };
        std::vector<Swap> swaps;
        for (size_t l = 0; l < k; ++l) {
            PlacedLights rest = without(cur.placed, l);
            std::vector<Rgb3> a;
            fit_placed(system_, rest, a);
            for (uint32_t j : search_.query(residual_of(system_, rest, a), options_.complements, on_grid(cur.placed))) {
                rest.add(candidates_.positions()[j], j, grid_light(j));
                swaps.push_back({fit_placed(system_, rest, a), l, j});
                rest.erase(rest.size() - 1);
            }
        }
        // ... and the other way round: add where light is missing, then drop whichever light is
        // then least needed (the removal above mostly refills the hole it made).
        for (uint32_t j : additions(cur.placed, cur.flux, options_.complements)) {
            PlacedLights more = cur.placed;
            more.add(candidates_.positions()[j], j, grid_light(j));
            const std::vector<double> drop = removal_errors(system_, more);
            for (size_t l = 0; l < k; ++l) swaps.push_back({drop[l], l, j});
        }
        std::stable_sort(swaps.begin(), swaps.end(), [](const Swap& x, const Swap& y) { return x.predicted < y.predicted; });
        for (size_t s = 0; s < std::min(options_.relocations, swaps.size()) && out.trials < budget_; ++s) {
            PlacedLights p = without(out.refined.placed, swaps[s].light);
            p.add(candidates_.positions()[swaps[s].candidate], swaps[s].candidate, grid_light(swaps[s].candidate));
            const std::vector<float> col = p.column.back();
            const size_t at = p.size() - 1;
            RefineResult t = trial(std::move(p), {&out.refined.placed.column[swaps[s].light], &col}, {at});
            if (judge(t)) break;
        }
    }

    LeastSquaresSystem& system_;
    const ComplementSearch& search_;
    const CandidateSet& candidates_;
    const ColumnSource& source_;
    const ContinuousSearchOptions& options_;
    const Progress& progress_;
    ContinuousSearchResult out;
    size_t budget_ = 0;
    double best_seen_ = 0;
    bool changed_any_ = false;
    // Per round of moves.
    size_t k_ = 0;
    bool changed_ = false, can_gain_ = false;
    RefineResult pruned_, grown_;
    bool have_pruned_ = false, have_grown_ = false;
};

}  // namespace

ContinuousSearchResult continuous_search(LeastSquaresSystem& system, const ComplementSearch& search,
                                         const CandidateSet& candidates, const ColumnSource& source,
                                         RefineResult start, const ContinuousSearchOptions& options,
                                         const Progress& progress) {
    return ContinuousSearch(system, search, candidates, source, options, progress, std::move(start)).run();
}

}  // namespace ilp::solver
