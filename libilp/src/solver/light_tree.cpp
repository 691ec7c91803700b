#include "solver/light_tree.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "solver/kernels.hpp"
#include "solver/nnls.hpp"
#include "parallel/parallel_for.hpp"

namespace ilp::solver {

// The tree works on one configuration that loses two lights and gains one per level. Its Gram
// matrix lives densely inside one IncrementalNnls per channel (one for a grey problem), whose
// Cholesky factor of the passive set survives from level to level: a level costs O(k^2) for the
// pair scan and the refits, plus one pass over the k member columns for the residual and one for
// the new light's Gram row (both parallel), instead of O(k^3) refactorisations and O(k^2) hash
// lookups. At P_initial ~ 900 lights (5,000 sensors) that is the difference between minutes and
// seconds.
std::vector<LightConfiguration> build_light_tree(LeastSquaresSystem& system,
                                                 const ComplementSearch& search,
                                                 const LightConfiguration& initial,
                                                 const Progress& progress) {
    std::vector<LightConfiguration> levels;
    levels.push_back(initial);
    const size_t p0 = initial.lights.size();
    if (p0 <= 1) return levels;
    const int channels = system.grey() ? 1 : 3;
    const size_t n3 = system.n3();
    const Rgb3& yy = system.yy();

    std::vector<uint32_t> members = initial.lights;
    std::vector<IncrementalNnls> sub;
    system.ensure_gram(members);
    {
        std::vector<double> row(p0), x(p0);
        for (int c = 0; c < channels; ++c) {
            IncrementalNnls s(1e-10, std::sqrt(yy[size_t(c)]), p0 + 1);
            for (size_t p = 0; p < p0; ++p) {
                for (size_t q = 0; q < p; ++q) row[q] = system.gram(members[p], members[q])[size_t(c)];
                s.append(row.data(), system.gram(members[p], members[p])[size_t(c)], system.b(members[p])[size_t(c)]);
            }
            for (size_t p = 0; p < p0; ++p) x[p] = initial.a[p][size_t(c)];
            s.set_x(x.data());
            s.solve();
            sub.push_back(std::move(s));
        }
    }
    auto ch = [&](int c) -> const IncrementalNnls& { return sub[size_t(std::min(c, channels - 1))]; };
    auto solved = [&] {
        LightConfiguration P;
        P.lights = members;
        P.a.resize(members.size());
        Rgb3 sq{};
        for (int c = 0; c < 3; ++c) {
            const IncrementalNnls& s = ch(c);
            for (size_t p = 0; p < members.size(); ++p) P.a[p][size_t(c)] = s.x(p);
            sq[size_t(c)] = c < channels ? s.squared_error(yy[size_t(c)]) : sq[0];
        }
        P.error = system.relative_error(sq);
        return P;
    };
    auto solve_all = [&] {
        for (auto& s : sub) s.solve();
    };

    const unsigned threads = system.threads();
    std::vector<double> row3, row;
    while (members.size() > 1) {
        const size_t k = members.size();
        // The closest pair by actual contributions: |a_s c_s - a_t c_t|^2 = sum_c a_sc^2 G_ss +
        // a_tc^2 G_tt - 2 a_sc a_tc G_st. Merging by actual (not unit-flux) contributions keeps
        // the strong distant lights apart (docs/method-findings.md: 21 % vs 74 % at the true light count).
        // Ties go to the lowest candidate pair, whatever the members' order.
        size_t bs = 0, bt = 1;
        double best = std::numeric_limits<double>::infinity();
        auto pair_key = [&](size_t s, size_t t) {
            uint32_t a = members[s], b = members[t];
            return a < b ? (uint64_t(a) << 32 | b) : (uint64_t(b) << 32 | a);
        };
        for (size_t s = 0; s < k; ++s)
            for (size_t t = s + 1; t < k; ++t) {
                double d = 0;
                for (int c = 0; c < 3; ++c) {
                    const IncrementalNnls& n = ch(c);
                    const double as = n.x(s), at = n.x(t);
                    d += as * as * n.gram(s, s) + at * at * n.gram(t, t) - 2 * as * at * n.gram(s, t);
                }
                if (d < best || (d == best && pair_key(s, t) < pair_key(bs, bt))) {
                    best = d;
                    bs = s;
                    bt = t;
                }
            }
        // Remove the higher index first: the last member moves into the hole.
        for (size_t i : {bt, bs}) {
            for (auto& s : sub) s.remove(i);
            members[i] = members.back();
            members.pop_back();
        }
        solve_all();
        const LightConfiguration Pr = solved();

        std::vector<uint32_t> exclude = members;
        std::sort(exclude.begin(), exclude.end());
        std::vector<uint32_t> rep = search.query(system.residual(Pr.lights, Pr.a), 1, exclude);
        if (!rep.empty()) {
            const uint32_t j = rep[0];
            const size_t km = members.size();
            row3.assign(3 * km, 0.0);
            const float* cj = system.column(j);
            parallel::parallel_partition(km, km * n3 >= (1u << 20) ? threads : 1, [&](size_t b0, size_t b1, unsigned) {
                for (size_t m = b0; m < b1; ++m) dot3d(cj, system.column(members[m]), system.weights3().data(), n3, &row3[3 * m]);
            });
            double diag[3];
            dot3d(cj, cj, system.weights3().data(), n3, diag);
            row.resize(km);
            for (int c = 0; c < channels; ++c) {
                for (size_t m = 0; m < km; ++m) row[m] = row3[3 * m + size_t(c)];
                sub[size_t(c)].append(row.data(), diag[c], system.b(j)[size_t(c)]);
            }
            members.push_back(j);
            solve_all();
            levels.push_back(solved());
        } else {
            levels.push_back(Pr);
        }
        progress.report("tree", double(p0 - members.size()) / double(std::max<size_t>(1, p0 - 1)));
    }
    std::reverse(levels.begin(), levels.end());
    return levels;
}

}  // namespace ilp::solver
