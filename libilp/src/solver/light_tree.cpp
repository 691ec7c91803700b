#include "solver/light_tree.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ilp::solver {

namespace {

// |a_s c_s - a_t c_t|^2 = sum_c a_sc^2 G_ss + a_tc^2 G_tt - 2 a_sc a_tc G_st: from the Gram
// cache, never from the sensor vectors. Merging by actual (not unit-flux) contributions keeps
// the strong distant lights apart (DESIGN §8: 21 % vs 74 % at the true light count).
double pair_distance(LeastSquaresSystem& sys, const LightConfiguration& P, size_t s, size_t t) {
    const Rgb3& gss = sys.gram(P.lights[s], P.lights[s]);
    const Rgb3& gtt = sys.gram(P.lights[t], P.lights[t]);
    const Rgb3& gst = sys.gram(P.lights[s], P.lights[t]);
    double d = 0;
    for (int c = 0; c < 3; ++c) {
        double as = P.a[s][c], at = P.a[t][c];
        d += as * as * gss[c] + at * at * gtt[c] - 2 * as * at * gst[c];
    }
    return d;
}

}  // namespace

std::vector<LightConfiguration> build_light_tree(LeastSquaresSystem& system,
                                                 const ComplementSearch& search,
                                                 const LightConfiguration& initial,
                                                 const Progress& progress) {
    std::vector<LightConfiguration> levels;
    LightConfiguration P = initial;
    system.ensure_gram(P.lights);
    levels.push_back(P);
    const size_t p0 = P.lights.size();
    while (P.lights.size() > 1) {
        const size_t k = P.lights.size();
        size_t bs = 0, bt = 1;
        double best = std::numeric_limits<double>::infinity();
        for (size_t s = 0; s < k; ++s)
            for (size_t t = s + 1; t < k; ++t) {
                double d = pair_distance(system, P, s, t);
                if (d < best) {
                    best = d;
                    bs = s;
                    bt = t;
                }
            }
        std::vector<uint32_t> reduced;
        reduced.reserve(k - 1);
        for (size_t p = 0; p < k; ++p)
            if (p != bs && p != bt) reduced.push_back(P.lights[p]);
        LightConfiguration Pr = fit_configuration(system, reduced, &P);

        std::vector<uint32_t> exclude = Pr.lights;
        std::sort(exclude.begin(), exclude.end());
        std::vector<uint32_t> rep = search.query(system.residual(Pr.lights, Pr.a), 1, exclude);
        if (!rep.empty()) reduced.push_back(rep[0]);
        P = fit_configuration(system, reduced, &Pr);
        levels.push_back(P);
        progress.report("tree", double(p0 - P.lights.size()) / double(std::max<size_t>(1, p0 - 1)));
    }
    std::reverse(levels.begin(), levels.end());
    return levels;
}

}  // namespace ilp::solver
