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

}  // namespace

ContinuousSearchResult continuous_search(LeastSquaresSystem& system, const ComplementSearch& search,
                                         const CandidateSet& candidates, const ColumnSource& source,
                                         RefineResult start, const ContinuousSearchOptions& options,
                                         const Progress& progress) {
    ContinuousSearchResult out;
    out.refined = std::move(start);
    RefineResult& cur = out.refined;
    if (cur.placed.size() == 0) return out;
    const size_t budget = options.max_trials > 0 ? options.max_trials : 4 * cur.placed.size() + 16;
    const size_t n3 = system.n3();
    auto grid_light = [&](uint32_t j) { return std::vector<float>(system.column(j), system.column(j) + n3); };
    // The grid candidates to add to `lights`: the `screen` best complements of the residual
    // (cosine to its positive part, as in the tree), re-ranked by the error they actually give
    // when added (NNLS, no estimator call), best `keep` returned. The cosine alone favours
    // candidates close to the goal surface that match one local peak of a refined residual.
    auto additions = [&](const PlacedLights& lights, const std::vector<Rgb3>& flux, size_t keep) {
        std::vector<std::pair<double, uint32_t>> ranked;
        PlacedLights more = lights;
        std::vector<Rgb3> a;
        for (uint32_t j : search.query(residual_of(system, lights, flux), std::max(keep, options.screen), on_grid(lights))) {
            more.add(candidates.positions()[j], j, grid_light(j));
            ranked.emplace_back(fit_placed(system, more, a), j);
            more.erase(more.size() - 1);
        }
        std::stable_sort(ranked.begin(), ranked.end(),
                         [](const auto& x, const auto& y) { return x.first < y.first; });
        std::vector<uint32_t> picked;
        for (size_t r = 0; r < ranked.size() && r < keep; ++r) picked.push_back(ranked[r].second);
        return picked;
    };
    // A trial refines `p`, moving the lights it added (indices) and those near the changed columns.
    auto trial = [&](PlacedLights p, const std::vector<const std::vector<float>*>& changed, std::vector<size_t> added) {
        ++out.trials;
        progress.report("refine", std::min(1.0, double(out.trials) / double(budget)));
        RefineOptions ro = options.trial;
        ro.movable = near_change(system, p, changed, std::move(added), options.trial_neighbours);
        RefineResult t = refine_placed(system, candidates, source, std::move(p), ro);
        out.estimator_calls += t.estimator_calls;
        return t;
    };
    // Prunes are measured against the best error reached, so a chain of them cannot drift up
    // by more than min_gain in all.
    double best_seen = cur.error;
    bool changed_any = false;
    while (out.trials < budget) {
        const size_t k = cur.placed.size();
        const std::vector<double> removal = removal_errors(system, cur.placed);
        std::vector<size_t> order(k);
        for (size_t l = 0; l < k; ++l) order[l] = l;
        std::stable_sort(order.begin(), order.end(), [&](size_t p, size_t q) { return removal[p] < removal[q]; });
        bool changed = false;
        auto accept = [&](RefineResult t, size_t& counter) {
            cur = std::move(t);
            best_seen = std::min(best_seen, cur.error);
            ++counter;
            changed = changed_any = true;
        };

        // Below min_gain no light can earn its place, and a relocation has nothing left to win.
        const bool can_gain = cur.error >= options.min_gain;
        // One rule for every trial, by the light count it ended with (a trial's refinement may
        // drop a light that became negligible): fewer lights must cost at most min_gain against
        // the best error reached, as many must gain 1 % and min_gain, more must gain eps_improv
        // and min_gain per step of the traversal's rule.
        auto judge = [&](RefineResult& t) {
            const size_t n = t.placed.size();
            const double gain = cur.error - t.error;
            if (n < k) {
                if (options.fixed_count || t.error > best_seen + options.min_gain) return false;
                accept(std::move(t), out.pruned);
            } else if (n == k) {
                if (!(t.error < cur.error * (1 - options.min_relocation_gain) && gain >= options.min_gain)) return false;
                accept(std::move(t), out.relocated);
            } else {
                const double eps = options.target_error > 0 && cur.error > options.target_error
                                       ? std::min(options.eps_improv, options.eps_improv_above_target)
                                       : options.eps_improv;
                if (options.fixed_count || !(t.error <= (1 - eps) * cur.error && gain >= options.min_gain))
                    return false;
                out.grown += n - k - 1;
                accept(std::move(t), out.grown);
            }
            return true;
        };

        // Prune. The refined k - 1 trial is kept: refilling its hole later is a relocation too.
        RefineResult pruned;
        bool have_pruned = false;
        if (k > 1 && (!options.fixed_count || can_gain)) {
            RefineResult t = trial(without(cur.placed, order[0]), {&cur.placed.column[order[0]]}, {});
            if (!judge(t) && t.placed.size() < k) {
                pruned = std::move(t);
                have_pruned = true;
            }
        }
        // Grow. The best k + 1 trial is kept even when it does not earn its light: dropping its
        // least needed light then is a relocation (add where light is missing, refine, drop what
        // became redundant), the one move that also fixes a light in the wrong room.
        RefineResult grown;
        bool have_grown = false;
        if (!changed && can_gain && (options.max_lights == 0 || k < options.max_lights)) {
            const std::vector<uint32_t> top = additions(cur.placed, cur.flux, options.complements);
            for (size_t g = 0; g < top.size() && g < (options.fixed_count ? 1 : top.size()); ++g) {
                if (out.trials >= budget) break;
                PlacedLights p = cur.placed;
                p.add(candidates.positions()[top[g]], top[g], grid_light(top[g]));
                const std::vector<float> col = p.column.back();
                RefineResult t = trial(std::move(p), {&col}, {k});
                if (judge(t)) break;
                if (t.placed.size() > k && (!have_grown || t.error < grown.error)) {
                    grown = std::move(t);
                    have_grown = true;
                }
            }
        }
        // Patience, as in the traversal: one more light that does not pay may still open the way
        // for the next; k + 2 (+ ...) lights are held to the same rule against k.
        if (!changed && !options.fixed_count && have_grown) {
            RefineResult chain = grown;
            for (size_t extra = 2; extra <= options.patience && out.trials < budget; ++extra) {
                if (options.max_lights > 0 && chain.placed.size() >= options.max_lights) break;
                const std::vector<uint32_t> top = additions(chain.placed, chain.flux, 1);
                if (top.empty()) break;
                PlacedLights p = chain.placed;
                p.add(candidates.positions()[top[0]], top[0], grid_light(top[0]));
                const std::vector<float> col = p.column.back();
                const size_t at = p.size() - 1;
                chain = trial(std::move(p), {&col}, {at});
                if (chain.placed.size() <= k) break;
                RefineResult candidate = chain;
                if (judge(candidate)) break;
            }
        }
        if (!changed && have_grown && grown.placed.size() > k && out.trials < budget) {
            const std::vector<double> drop = removal_errors(system, grown.placed);
            const size_t l = size_t(std::min_element(drop.begin(), drop.end()) - drop.begin());
            RefineResult t = trial(without(grown.placed, l), {&grown.placed.column[l]}, {});
            judge(t);
        }
        if (!changed && can_gain && have_pruned && pruned.placed.size() < k && out.trials < budget) {
            const std::vector<uint32_t> top = additions(pruned.placed, pruned.flux, 1);
            if (!top.empty()) {
                PlacedLights p = pruned.placed;
                p.add(candidates.positions()[top[0]], top[0], grid_light(top[0]));
                const std::vector<float> col = p.column.back();
                const size_t at = p.size() - 1;
                RefineResult t = trial(std::move(p), {&col}, {at});
                judge(t);
            }
        }
        if (!changed && can_gain && out.trials < budget) {
            // Every light's best swaps, ranked by the error they give before any refinement
            // (the other lights stay where they are, so this costs no estimator call); only the
            // most promising are refined.
            struct Swap {
                double predicted;
                size_t light;
                uint32_t candidate;
            };
            std::vector<Swap> swaps;
            for (size_t l = 0; l < k; ++l) {
                PlacedLights rest = without(cur.placed, l);
                std::vector<Rgb3> a;
                fit_placed(system, rest, a);
                for (uint32_t j : search.query(residual_of(system, rest, a), options.complements, on_grid(cur.placed))) {
                    rest.add(candidates.positions()[j], j, grid_light(j));
                    swaps.push_back({fit_placed(system, rest, a), l, j});
                    rest.erase(rest.size() - 1);
                }
            }
            // ... and the other way round: add where light is missing, then drop whichever light
            // is then least needed (the removal above mostly refills the hole it made).
            for (uint32_t j : additions(cur.placed, cur.flux, options.complements)) {
                PlacedLights more = cur.placed;
                more.add(candidates.positions()[j], j, grid_light(j));
                const std::vector<double> drop = removal_errors(system, more);
                for (size_t l = 0; l < k; ++l) swaps.push_back({drop[l], l, j});
            }
            std::stable_sort(swaps.begin(), swaps.end(),
                             [](const Swap& x, const Swap& y) { return x.predicted < y.predicted; });
            for (size_t s = 0; s < std::min(options.relocations, swaps.size()) && out.trials < budget; ++s) {
                PlacedLights p = without(cur.placed, swaps[s].light);
                p.add(candidates.positions()[swaps[s].candidate], swaps[s].candidate, grid_light(swaps[s].candidate));
                const std::vector<float> col = p.column.back();
                const size_t at = p.size() - 1;
                RefineResult t = trial(std::move(p), {&cur.placed.column[swaps[s].light], &col}, {at});
                if (judge(t)) break;
            }
        }
        if (!changed) break;
    }
    if (changed_any) {
        RefineResult f = refine_placed(system, candidates, source, cur.placed, options.final_refine);
        if (f.error <= cur.error) cur = std::move(f);
    }
    return out;
}

}  // namespace ilp::solver
