#include "solver/light_configuration.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "solver/nnls.hpp"

namespace ilp::solver {

LightConfiguration fit_configuration(LeastSquaresSystem& system, std::vector<uint32_t> lights,
                                     const LightConfiguration* warm) {
    LightConfiguration out;
    const size_t k = lights.size();
    out.a.assign(k, Rgb3{0, 0, 0});
    if (k > 16) system.ensure_gram(lights);
    std::vector<double> g(k * k), b(k), x(k);
    std::unordered_map<uint32_t, size_t> warm_at;
    if (warm)
        for (size_t p = 0; p < warm->lights.size(); ++p) warm_at.emplace(warm->lights[p], p);
    // Grey problems (white goal, grey contributions: every direct-light goal in white) have
    // three identical channels; solving one and copying it is exact and three times cheaper.
    bool grey = system.yy()[0] == system.yy()[1] && system.yy()[1] == system.yy()[2];
    for (size_t p = 0; p < k && grey; ++p) {
        const Rgb3& bp = system.b(lights[p]);
        grey = bp[0] == bp[1] && bp[1] == bp[2];
        for (size_t q = p; q < k && grey; ++q) {
            const Rgb3& gpq = system.gram(lights[p], lights[q]);
            grey = gpq[0] == gpq[1] && gpq[1] == gpq[2];
        }
    }
    Rgb3 squared{};
    for (int c = 0; c < 3; ++c) {
        if (grey && c > 0) {
            for (size_t p = 0; p < k; ++p) out.a[p][c] = out.a[p][0];
            squared[c] = squared[0];
            continue;
        }
        for (size_t p = 0; p < k; ++p) {
            for (size_t q = p; q < k; ++q) g[p * k + q] = g[q * k + p] = system.gram(lights[p], lights[q])[c];
            b[p] = system.b(lights[p])[c];
            auto it = warm_at.find(lights[p]);
            x[p] = it != warm_at.end() ? warm->a[it->second][c] : 0.0;
        }
        nnls_gram(g.data(), b.data(), k, x.data(), 1e-10, std::sqrt(system.yy()[c]));
        // Error straight from the normal equations: |y|^2 - 2 b.x + x.Gx.
        double e = system.yy()[c];
        for (size_t p = 0; p < k; ++p) {
            out.a[p][c] = x[p];
            double gx = 0;
            for (size_t q = 0; q < k; ++q) gx += g[p * k + q] * x[q];
            e += x[p] * (gx - 2 * b[p]);
        }
        squared[c] = std::max(0.0, e);
    }
    out.lights = std::move(lights);
    out.error = system.relative_error(squared);
    return out;
}

}  // namespace ilp::solver
