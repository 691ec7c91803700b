// The requirements LP, built column by column for CLP (see flux_lp.hpp).
#include "requirements/flux_lp.hpp"

#include <algorithm>
#include <cmath>

#include <ClpSimplex.hpp>

namespace ilp::requirements {

namespace {

// The rows of `regions` (a subset of the problem's when `only` >= 0) and the columns in CLP's
// column-major form, each light's flux scaled to z_j = x_j / scale_j so that the columns are
// of comparable size (scale_j: upper_j when finite, else the flux that brings the light's
// brightest sensor to the largest requirement).
struct LpMatrix {
    std::vector<int> start, index;
    std::vector<double> value, row_lo, row_hi, col_lo, col_hi, obj, scale;
    std::vector<int> mean_row;  // per region, the row of its mean (or -1)
};

LpMatrix build(const FluxProblem& p, long only, bool with_mean_bound) {
    const double inf = COIN_DBL_MAX;
    const size_t nl = p.columns.size();
    LpMatrix m;
    double level = 1;
    for (const RegionLimits& r : p.regions) {
        level = std::max(level, r.mean_min);
        if (std::isfinite(r.max)) level = std::max(level, r.max);
    }
    m.scale.assign(nl, 1.0);
    for (size_t j = 0; j < nl; ++j) {
        if (std::isfinite(p.upper[j]) && p.upper[j] > 0) {
            m.scale[j] = p.upper[j];
        } else {
            float peak = 0;
            for (size_t i = 0; i < p.sensors; ++i) peak = std::max(peak, p.columns[j][i]);
            m.scale[j] = peak > 0 ? level / double(peak) : 1.0;
        }
    }
    // Rows: per region, its mean (when asked or needed), then its U0 rows, then its max rows.
    struct Row {
        size_t region;
        long sensor;   // -1: the mean row
        bool uniformity;
    };
    std::vector<Row> rows;
    m.mean_row.assign(p.regions.size(), -1);
    for (size_t r = 0; r < p.regions.size(); ++r) {
        if (only >= 0 && size_t(only) != r) continue;
        const RegionLimits& g = p.regions[r];
        if (g.sensors.empty()) continue;
        if (g.mean_min > 0 || g.uniformity > 0 || only >= 0) {
            m.mean_row[r] = int(rows.size());
            rows.push_back({r, -1, false});
            m.row_lo.push_back(with_mean_bound ? g.mean_min : -inf);
            m.row_hi.push_back(inf);
        }
        if (g.uniformity > 0)
            for (uint32_t i : g.sensors) {
                rows.push_back({r, long(i), true});
                m.row_lo.push_back(0);
                m.row_hi.push_back(inf);
            }
        if (std::isfinite(g.max))
            for (uint32_t i : g.sensors) {
                rows.push_back({r, long(i), false});
                m.row_lo.push_back(-inf);
                m.row_hi.push_back(g.max);
            }
    }
    std::vector<double> mean(p.regions.size());
    m.start.push_back(0);
    for (size_t j = 0; j < nl; ++j) {
        const float* a = p.columns[j];
        const double s = m.scale[j];
        for (size_t r = 0; r < p.regions.size(); ++r) {
            const std::vector<uint32_t>& over =
                p.regions[r].mean_sensors.empty() ? p.regions[r].sensors : p.regions[r].mean_sensors;
            double sum = 0;
            for (uint32_t i : over) sum += a[i];
            mean[r] = over.empty() ? 0.0 : sum / double(over.size());
        }
        for (size_t k = 0; k < rows.size(); ++k) {
            const Row& w = rows[k];
            double v;
            if (w.sensor < 0) v = mean[w.region];
            else if (w.uniformity) v = double(a[w.sensor]) - p.regions[w.region].uniformity * mean[w.region];
            else v = a[w.sensor];
            v *= s;
            if (v != 0) {
                m.index.push_back(int(k));
                m.value.push_back(v);
            }
        }
        m.start.push_back(int(m.index.size()));
        m.col_lo.push_back(p.lower[j] / s);
        m.col_hi.push_back(std::isfinite(p.upper[j]) ? p.upper[j] / s : inf);
        m.obj.push_back(p.cost[j] * s);
    }
    return m;
}

int run(ClpSimplex& model) {
    model.setLogLevel(0);
    model.setMaximumIterations(1000000);
    model.dual();
    if (model.status() != 0 && model.status() != 1 && model.status() != 2) model.primal();  // a retry from where it stopped
    return model.status();
}

}  // namespace

FluxSolution solve_flux_lp(const FluxProblem& p) {
    FluxSolution out;
    const size_t nl = p.columns.size();
    out.flux.assign(nl, 0.0);
    if (nl == 0) {
        bool needs = false;
        for (const RegionLimits& r : p.regions) needs = needs || (r.mean_min > 0 && !r.sensors.empty());
        out.feasible = !needs;
        out.status = needs ? 1 : 0;
        return out;
    }
    const LpMatrix m = build(p, -1, true);
    ClpSimplex model;
    model.loadProblem(int(nl), int(m.row_lo.size()), m.start.data(), m.index.data(), m.value.data(), m.col_lo.data(),
                      m.col_hi.data(), m.obj.data(), m.row_lo.data(), m.row_hi.data());
    out.status = run(model);
    out.feasible = out.status == 0;
    if (!out.feasible) return out;
    const double* z = model.getColSolution();
    out.objective = 0;
    for (size_t j = 0; j < nl; ++j) {
        out.flux[j] = std::clamp(z[j] * m.scale[j], p.lower[j], p.upper[j]);
        out.objective += p.cost[j] * out.flux[j];
    }
    return out;
}

double max_region_mean(const FluxProblem& p, size_t r) {
    const size_t nl = p.columns.size();
    if (nl == 0 || r >= p.regions.size() || p.regions[r].sensors.empty()) return 0.0;
    LpMatrix m = build(p, long(r), false);
    const int row = m.mean_row[r];
    // Maximise the mean: the objective is -mean (CLP minimises), read off the mean row's entries.
    std::fill(m.obj.begin(), m.obj.end(), 0.0);
    for (size_t j = 0; j < nl; ++j)
        for (int k = m.start[j]; k < m.start[j + 1]; ++k)
            if (m.index[size_t(k)] == row) m.obj[j] = -m.value[size_t(k)];
    ClpSimplex model;
    model.loadProblem(int(nl), int(m.row_lo.size()), m.start.data(), m.index.data(), m.value.data(), m.col_lo.data(),
                      m.col_hi.data(), m.obj.data(), m.row_lo.data(), m.row_hi.data());
    const int status = run(model);
    if (status == 2) return std::numeric_limits<double>::infinity();  // unbounded above
    if (status != 0) return 0.0;
    return std::max(0.0, -model.objectiveValue());
}

}  // namespace ilp::requirements
