// Photometry (photometry.hpp): unfolding a file's symmetric table into the full C-gamma table,
// the bilinear intensity lookup, the flux integral and the per-unit-flux profile; and
// load_photometry(), which picks the reader by extension.
#include <algorithm>
#include <cctype>
#include <cmath>

#include "core/input_file.hpp"
#include "ilp/error.hpp"
#include "ilp/photometry.hpp"
#include "luminaire/photometric_table.hpp"

namespace ilp {
namespace luminaire {
namespace {

constexpr double kPhotometryPi = 3.14159265358979323846;
constexpr double kGammaStep = 1e-3;  // degrees: width of the step to 0 outside a file's gamma

// Index i with axis[i] <= x <= axis[i + 1] and the weight of axis[i + 1] (axis ascending, >= 2).
void photometric_bracket(const std::vector<double>& axis, double x, size_t& i, double& t) {
    const auto it = std::upper_bound(axis.begin(), axis.end(), x);
    size_t hi = size_t(it - axis.begin());
    if (hi == 0) hi = 1;
    if (hi >= axis.size()) hi = axis.size() - 1;
    i = hi - 1;
    const double span = axis[hi] - axis[i];
    t = span > 0 ? std::clamp((x - axis[i]) / span, 0.0, 1.0) : 0.0;
}

// The C angle of the file's table that holds the value of full-circle angle c (degrees, [0, 360]).
double source_angle(CSymmetry s, double c) {
    switch (s) {
        case CSymmetry::Rotational: return 0;
        case CSymmetry::Quadrant:
            if (c <= 90) return c;
            if (c <= 180) return 180 - c;
            if (c <= 270) return c - 180;
            return 360 - c;
        case CSymmetry::Plane0_180: return c <= 180 ? c : 360 - c;
        case CSymmetry::Plane90_270:
            if (c < 90) return 180 - c;
            if (c > 270) return 540 - c;
            return c;
        case CSymmetry::None: return c;
    }
    return c;
}

// The images of a file angle under the symmetry's reflections, within [0, 360].
void symmetry_images(CSymmetry s, double a, std::vector<double>& out) {
    out.push_back(a);
    switch (s) {
        case CSymmetry::Rotational: break;
        case CSymmetry::Quadrant:
            out.push_back(180 - a);
            out.push_back(180 + a);
            out.push_back(360 - a);
            break;
        case CSymmetry::Plane0_180: out.push_back(360 - a); break;
        case CSymmetry::Plane90_270: out.push_back(a <= 180 ? 180 - a : 540 - a); break;
        case CSymmetry::None: break;
    }
}

}  // namespace

double table_flux(const std::vector<double>& gamma, const std::vector<double>& c_planes,
                  const std::vector<double>& values) {
    // Per C interval the interpolant is linear in C (trapezoid rule, exact); per gamma interval it
    // is linear in gamma, whose integral against sin(gamma) has the closed form below.
    const size_t n = gamma.size();
    double total = 0;
    for (size_t ic = 0; ic + 1 < c_planes.size(); ++ic) {
        const double dc = (c_planes[ic + 1] - c_planes[ic]) * kPhotometryPi / 180.0;
        for (size_t ig = 0; ig + 1 < n; ++ig) {
            const double g0 = gamma[ig] * kPhotometryPi / 180.0, g1 = gamma[ig + 1] * kPhotometryPi / 180.0;
            const double h = g1 - g0;
            const double band = std::cos(g0) - std::cos(g1);
            const double w1 = (std::sin(g1) - std::sin(g0)) / h - std::cos(g1);
            const double w0 = band - w1;
            const double v0 = 0.5 * (values[ic * n + ig] + values[(ic + 1) * n + ig]);
            const double v1 = 0.5 * (values[ic * n + ig + 1] + values[(ic + 1) * n + ig + 1]);
            total += (w0 * v0 + w1 * v1) * dc;
        }
    }
    return total;
}

void unfold_into(Photometry& p, const FileTable& t, int line) {
    const size_t ng = t.gamma.size();
    // The file's C axis, extended to 360 for a table without symmetry.
    std::vector<double> src_c = t.c_planes;
    std::vector<double> src_v = t.candela;
    if (t.symmetry == CSymmetry::None && src_c.back() < 360) {
        src_c.push_back(360);
        src_v.insert(src_v.end(), t.candela.begin(), t.candela.begin() + long(ng));
    }
    // Full C axis: every image of the file's angles, and 0 and 360.
    std::vector<double> full{0, 360};
    for (double a : t.c_planes) symmetry_images(t.symmetry, a, full);
    std::sort(full.begin(), full.end());
    std::vector<double> c_axis;
    for (double c : full) {
        if (c < 0 || c > 360) continue;
        if (c_axis.empty() || c - c_axis.back() > 1e-9) c_axis.push_back(c);
    }
    c_axis.back() = 360;
    // Full gamma axis: the file's, with a step to 0 down to 0 and up to 180 where it stops short.
    bool lead = false, trail = false;
    for (size_t c = 0; c < t.c_planes.size(); ++c) {
        lead = lead || t.candela[c * ng] != 0;
        trail = trail || t.candela[c * ng + ng - 1] != 0;
    }
    std::vector<double> g_axis;
    size_t g_offset = 0;
    if (t.gamma.front() > 0) {
        g_axis.push_back(0);
        if (lead && t.gamma.front() > kGammaStep) g_axis.push_back(t.gamma.front() - kGammaStep);
        g_offset = g_axis.size();
    }
    g_axis.insert(g_axis.end(), t.gamma.begin(), t.gamma.end());
    if (t.gamma.back() < 180) {
        if (trail && t.gamma.back() < 180 - kGammaStep) g_axis.push_back(t.gamma.back() + kGammaStep);
        g_axis.push_back(180);
    }
    const size_t n = g_axis.size();
    std::vector<double> table(c_axis.size() * n, 0.0);
    for (size_t ic = 0; ic < c_axis.size(); ++ic) {
        const double c = ic + 1 == c_axis.size() ? 0.0 : c_axis[ic];  // the 360 plane repeats 0
        const double a = source_angle(t.symmetry, c);
        size_t i0 = 0, i1 = 0;
        double w = 0;
        if (src_c.size() > 1) {
            photometric_bracket(src_c, a, i0, w);
            i1 = i0 + 1;
        }
        for (size_t g = 0; g < ng; ++g)
            table[ic * n + g_offset + g] = (1 - w) * src_v[i0 * ng + g] + w * src_v[i1 * ng + g];
    }
    p.gamma = std::move(g_axis);
    p.c_planes = std::move(c_axis);
    p.candela = std::move(table);
    p.flux = table_flux(p.gamma, p.c_planes, p.candela);
    if (!(p.flux > 0) || !std::isfinite(p.flux))
        throw Error(p.source, line, "the candela table emits no light (every value is 0)");
}

}  // namespace luminaire

double Photometry::intensity(double gamma_deg, double c_deg) const {
    if (gamma.size() < 2 || c_planes.size() < 2) return 0;
    const double g = std::clamp(gamma_deg, 0.0, 180.0);
    double c = std::fmod(c_deg, 360.0);
    if (c < 0) c += 360.0;
    size_t ig, ic;
    double tg, tc;
    ilp::luminaire::photometric_bracket(gamma, g, ig, tg);
    ilp::luminaire::photometric_bracket(c_planes, c, ic, tc);
    const size_t n = gamma.size();
    const double* r0 = candela.data() + ic * n;
    const double* r1 = candela.data() + (ic + 1) * n;
    const double a = r0[ig] + tg * (r0[ig + 1] - r0[ig]);
    const double b = r1[ig] + tg * (r1[ig + 1] - r1[ig]);
    return a + tc * (b - a);
}

EmissionProfile Photometry::profile() const {
    if (!(flux > 0)) throw Error(source, 0, "photometry has no flux to normalise by");
    EmissionProfile e;
    e.gamma.assign(gamma.begin(), gamma.end());
    e.c_planes.assign(c_planes.begin(), c_planes.end());
    e.intensity.reserve(candela.size());
    for (double v : candela) e.intensity.push_back(float(v / flux));
    e.validate(source.c_str());
    return e;
}

Photometry load_photometry(const std::string& path) {
    std::string ext;
    const size_t dot = path.find_last_of('.');
    const size_t slash = path.find_last_of('/');
    if (dot != std::string::npos && (slash == std::string::npos || dot > slash))
        for (char ch : path.substr(dot + 1)) ext += char(std::tolower(static_cast<unsigned char>(ch)));
    if (ext != "ies" && ext != "ldt")
        throw Error(path, 0, "unknown photometric file type (expected a .ies or .ldt file)");
    // Plain files only (a FIFO would block, a device never end), at most 16 MiB: real
    // photometric files are a few kB.
    const std::string text = ilp::core::read_input_file(path, "photometric file", size_t(16) << 20);
    return ext == "ies" ? parse_ies(text, path) : parse_ldt(text, path);
}

}  // namespace ilp
