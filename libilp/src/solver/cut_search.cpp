#include "solver/cut_search.hpp"

#include <algorithm>
#include <cmath>
#include <iterator>
#include <map>

#include "random/random.hpp"

namespace ilp::solver {

namespace {

std::vector<uint32_t> sorted(std::vector<uint32_t> v) {
    std::sort(v.begin(), v.end());
    return v;
}

// Memoised fits and complement queries: once the annealing settles, most mutations revisit
// states it has already seen, and a query costs a full pass over the matrix.
class Memo {
public:
    Memo(LeastSquaresSystem& system, const ComplementSearch& search) : system_(system), search_(search) {}

    const LightConfiguration& fit(const std::vector<uint32_t>& lights, const LightConfiguration* warm) {
        auto key = sorted(lights);
        auto it = fits_.find(key);
        if (it != fits_.end()) return it->second;
        ++evaluations;
        return fits_.emplace(key, fit_configuration(system_, key, warm)).first->second;
    }

    // Complements for `rest` (a fitted configuration), skipping every member of `state`.
    const std::vector<uint32_t>& complements(const LightConfiguration& rest,
                                             const std::vector<uint32_t>& state, size_t m) {
        auto key = sorted(state);
        key.push_back(uint32_t(-1));
        for (uint32_t j : sorted(rest.lights)) key.push_back(j);
        auto it = queries_.find(key);
        if (it != queries_.end()) return it->second;
        // The state is `rest` plus the light the mutation dropped: the scan over every candidate
        // is shared by the queries of one `rest`, whichever light was dropped from it.
        std::vector<uint32_t> rest_key = sorted(rest.lights), extra;
        const std::vector<uint32_t> state_key = sorted(state);
        std::set_difference(state_key.begin(), state_key.end(), rest_key.begin(), rest_key.end(),
                            std::back_inserter(extra));
        if (extra.size() != 1 || rest_key.size() + 1 != state_key.size())
            return queries_.emplace(key, search_.query(system_.residual(rest.lights, rest.a), m, state_key))
                .first->second;
        rest_key.push_back(uint32_t(m));
        const std::vector<float> residual = system_.residual(rest.lights, rest.a);
        auto sl = shortlists_.find(rest_key);
        if (sl == shortlists_.end()) {
            std::vector<uint32_t> exclude(rest_key.begin(), rest_key.end() - 1);
            sl = shortlists_.emplace(rest_key, search_.shortlist(residual, m, exclude)).first;
        }
        return queries_.emplace(key, search_.query(sl->second, residual, extra[0])).first->second;
    }

    size_t evaluations = 0;

private:
    LeastSquaresSystem& system_;
    const ComplementSearch& search_;
    std::map<std::vector<uint32_t>, LightConfiguration> fits_;
    std::map<std::vector<uint32_t>, std::vector<uint32_t>> queries_;
    std::map<std::vector<uint32_t>, ComplementShortlist> shortlists_;  // by rest (sorted) and m
};

}  // namespace

AnnealingResult anneal_cut(LeastSquaresSystem& system, const ComplementSearch& search,
                           const LightConfiguration& start, const AnnealingOptions& options,
                           const Progress& progress, double progress_begin, double progress_end) {
    Memo memo(system, search);
    random::Random rng(options.seed);
    AnnealingResult result;
    LightConfiguration current = memo.fit(start.lights, &start);
    result.best = current;
    const size_t k = current.lights.size();
    if (k == 0 || options.iterations == 0) return result;
    const double e0 = std::max(current.error, 1e-9);
    const double t0 = 0.05 * e0, t1 = 0.0005 * e0;
    size_t since_best = 0;
    for (size_t it = 0; it < options.iterations; ++it) {
        const double temperature =
            t0 * std::pow(t1 / t0, double(it) / double(std::max<size_t>(1, options.iterations - 1)));
        const size_t drop = rng.below(k);
        std::vector<uint32_t> rest;
        rest.reserve(k);
        for (size_t p = 0; p < k; ++p)
            if (p != drop) rest.push_back(current.lights[p]);
        const LightConfiguration rest_fit = memo.fit(rest, &current);
        const std::vector<uint32_t>& top = memo.complements(rest_fit, current.lights, options.mutation_candidates);
        if (!top.empty()) {
            rest.push_back(top[rng.below(top.size())]);
            const LightConfiguration& next = memo.fit(rest, &rest_fit);
            const double delta = next.error - current.error;
            // Draw the acceptance number every time, so the random stream (and thus the result)
            // does not depend on the floating-point outcome of the comparison.
            const double u = rng.uniform();
            if (delta <= 0 || u < std::exp(-delta / temperature)) current = next;
        }
        if (current.error < result.best.error) {
            result.best = current;
            since_best = 0;
        } else {
            ++since_best;
        }
        result.convergence.push_back(result.best.error);
        if ((it & 15) == 0)
            progress.report("cut search", progress_begin + (progress_end - progress_begin) * double(it) /
                                                               double(options.iterations));
        if (since_best >= options.patience) break;
    }
    result.evaluations = memo.evaluations;
    return result;
}

CutSearchResult search_cuts(LeastSquaresSystem& system, const ComplementSearch& search,
                            const std::vector<LightConfiguration>& levels, const SolveOptions& options,
                            const AnnealingOptions& annealing, const Progress& progress) {
    CutSearchResult out;
    const size_t p0 = levels.size();
    size_t limit = options.max_lights > 0 ? std::min(options.max_lights, p0) : p0;
    for (size_t k = 1; k <= p0; ++k) {
        CutOutcome c;
        c.light_count = k;
        c.tree_error = levels[k - 1].error;
        out.cuts.push_back(std::move(c));
    }
    auto anneal = [&](size_t k, double pb, double pe) {
        AnnealingOptions o = annealing;
        // One stream per cut, so a cut's result does not depend on which cuts came before.
        o.seed = annealing.seed * 0x9E3779B97F4A7C15ull + k;
        CutOutcome& c = out.cuts[k - 1];
        c.annealing = anneal_cut(system, search, levels[k - 1], o, progress, pb, pe);
        c.annealed = true;
        return c.annealing.best;
    };

    if (options.exact_lights > 0) {
        out.best = anneal(options.exact_lights, 0, 1);
        out.chosen_light_count = options.exact_lights;
        return out;
    }

    double threshold = 100.0 * options.eps_opt;
    double min_tree = INFINITY;
    for (size_t k = 1; k <= limit; ++k) min_tree = std::min(min_tree, levels[k - 1].error);
    if (min_tree > threshold) threshold = 1.1 * min_tree;

    bool have = false;
    size_t misses = 0;
    for (size_t k = 1; k <= limit; ++k) {
        if (levels[k - 1].error > threshold) continue;
        LightConfiguration cfg = anneal(k, double(k - 1) / double(limit), double(k) / double(limit));
        if (!have) {
            out.best = cfg;
            out.chosen_light_count = k;
            have = true;
            if (out.best.error <= 0) break;
            continue;
        }
        const double improvement = (out.best.error - cfg.error) / out.best.error;
        if (improvement < options.eps_improv) {
            if (++misses >= std::max<size_t>(1, options.improv_patience)) break;
            continue;
        }
        misses = 0;
        out.best = cfg;
        out.chosen_light_count = k;
        if (out.best.error <= 0) break;
    }
    return out;
}

}  // namespace ilp::solver
