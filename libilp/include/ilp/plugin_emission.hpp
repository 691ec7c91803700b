// The plugin SDK's side of luminaires (ILP_CAP_EMISSION_PROFILES): a plugin's own copy of the
// emission profiles the host gives to set_profiles (ilp_emission_profile, plugin_abi.h), and
// the intensity of a light toward a direction, with the angle conventions of ilp/emission.hpp.
// Header-only, like the rest of the SDK: a plugin links nothing of libilp.
//
//   gamma = angle from the light's nadir (0) to the direction, 0..180 degrees;
//   C     = azimuth around the nadir from c0 (0) towards cross(c0, nadir) (90), 0..360;
//   intensity(gamma, C) bilinear in the table, per unit flux (W/sr per W; 1 / (4 pi) when
//   isotropic), so irradiance = intensity * cos(theta) / d^2 for a light of unit flux.
#pragma once
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ilp/plugin.hpp"

namespace ilp::plugin {

class EmissionProfiles {
public:
    struct Table {
        std::vector<float> gamma;      // degrees, ascending, 0 .. 180
        std::vector<float> c_planes;   // degrees, ascending, 0 .. 360
        std::vector<float> intensity;  // [c * gamma.size() + g]
        // Derived by assign(), for speed only (the values are the same without them):
        bool rotational = false;       // every C plane equal: C need not be computed
        float gamma_step = 0;          // > 0 when the gamma angles are evenly spaced
        float c_step = 0;              // > 0 when the C angles are evenly spaced
        std::vector<float> cos_gamma, sin_gamma, gamma_width;  // per sample / interval (radians)
        std::vector<uint32_t> z_start;  // per bin of cos(gamma) over [-1, 1]: a first interval to try
    };
    static constexpr size_t kZBins = 512;

    // Copies and checks the host's profiles (the host's buffers live only for the call). Throws
    // Failure (invalid argument) naming the profile and the rule it breaks.
    void assign(const ilp_emission_profile* profiles, size_t count) {
        std::vector<Table> tables(count);
        for (size_t i = 0; i < count; ++i) {
            const ilp_emission_profile& p = profiles[i];
            check_profile(p, "emission profile " + std::to_string(i));
            Table& t = tables[i];
            t.gamma.assign(p.gamma, p.gamma + p.gamma_count);
            t.c_planes.assign(p.c_planes, p.c_planes + p.c_count);
            t.intensity.assign(p.intensity, p.intensity + p.gamma_count * p.c_count);
            t.rotational = true;
            for (size_t k = p.gamma_count; k < t.intensity.size() && t.rotational; ++k)
                t.rotational = t.intensity[k] == t.intensity[k % p.gamma_count];
            t.gamma_step = even_step(t.gamma);
            t.c_step = even_step(t.c_planes);
            for (size_t g = 0; g < t.gamma.size(); ++g) {
                const double r = double(t.gamma[g]) * 0.0174532925199432958;
                t.cos_gamma.push_back(float(std::cos(r)));
                t.sin_gamma.push_back(float(std::sin(r)));
                if (g + 1 < t.gamma.size())
                    t.gamma_width.push_back(float((double(t.gamma[g + 1]) - t.gamma[g]) * 0.0174532925199432958));
            }
            // Bin b covers z in [1 - (b + 1) h, 1 - b h], h = 2 / kZBins: start from the last
            // interval whose upper end (cos_gamma[i]) is >= the bin's top; gamma_interval steps on.
            t.z_start.resize(kZBins + 1);
            size_t at = 0;
            for (size_t b = 0; b <= kZBins; ++b) {
                const float top = 1.0f - 2.0f * float(b) / float(kZBins);
                while (at + 2 < t.cos_gamma.size() && t.cos_gamma[at + 1] > top) ++at;
                t.z_start[b] = uint32_t(at);
            }
        }
        tables_ = std::move(tables);
    }

    size_t size() const { return tables_.size(); }
    const std::vector<Table>& tables() const { return tables_; }

    // Throws Failure (invalid argument) when light `l`'s record names no profile given to assign()
    // or its frame is not a unit nadir with a unit c0 orthogonal to it.
    void check(const ilp_light_emission& e, size_t l) const { check_emission(e, l, tables_.size()); }

    // Intensity per unit flux of a light with record e toward the unit direction d (leaving the
    // light). 1 / (4 pi) for an isotropic light.
    float toward(const ilp_light_emission& e, const float d[3]) const {
        if (e.profile == ILP_ISOTROPIC) return 0.0795774715459476679f;
        const Table& t = tables_[e.profile];
        const float c90[3] = {e.c0[1] * e.nadir[2] - e.c0[2] * e.nadir[1], e.c0[2] * e.nadir[0] - e.c0[0] * e.nadir[2],
                              e.c0[0] * e.nadir[1] - e.c0[1] * e.nadir[0]};
        // gamma from atan2 of the components along and across the nadir, not acos of the
        // cosine: well-conditioned near 0 and 180 degrees, where acos loses half the digits.
        const float z = dot3(d, e.nadir);
        const float x = dot3(d, e.c0), y = dot3(d, c90);
        // gamma's interval by its cosine, and the offset into it from the sine of the angle
        // difference (no arc tangent: this lookup runs once per lit shadow ray).
        size_t ig;
        float tg;
        gamma_interval(t, z, std::sqrt(x * x + y * y), ig, tg);
        const size_t n = t.gamma.size();
        const float* i0 = t.intensity.data();
        if (t.rotational) return i0[ig] + tg * (i0[ig + 1] - i0[ig]);
        float c = (x == 0 && y == 0) ? 0.0f : std::atan2(y, x) * 57.2957795130823209f;
        if (c < 0) c += 360.0f;
        size_t ic;
        float tc;
        bracket(t.c_planes, t.c_step, c, ic, tc);
        const float* r0 = i0 + ic * n;
        const float* r1 = r0 + n;
        const float a = r0[ig] + tg * (r0[ig + 1] - r0[ig]);
        const float b = r1[ig] + tg * (r1[ig + 1] - r1[ig]);
        return a + tc * (b - a);
    }

    // Bilinear lookup of a table at (gamma, C) degrees, gamma in [0, 180], C in [0, 360] (the
    // same values as toward(), by angles instead of a direction).
    static float lookup(const Table& t, float gamma, float c) {
        size_t ig, ic;
        float tg, tc;
        bracket(t.gamma, t.gamma_step, gamma, ig, tg);
        bracket(t.c_planes, t.c_step, c, ic, tc);
        const size_t n = t.gamma.size();
        const float* r0 = t.intensity.data() + ic * n;
        const float* r1 = r0 + n;
        const float a = r0[ig] + tg * (r0[ig + 1] - r0[ig]);
        const float b = r1[ig] + tg * (r1[ig + 1] - r1[ig]);
        return a + tc * (b - a);
    }

private:
    // For a direction at cos(gamma) = z, sin(gamma) = rho (>= 0): the interval
    // [gamma[i], gamma[i + 1]] holding gamma and the weight of gamma[i + 1], as bracket() on the
    // angle would give. The offset delta = gamma - gamma[i] has sin(delta) = rho cos(gamma[i]) -
    // z sin(gamma[i]); within 0.25 rad its arcsine series to s^7 is exact to float precision.
    static void gamma_interval(const Table& t, float z, float rho, size_t& i, float& w) {
        // cos_gamma descends: the last of the first n - 1 samples >= z, from the bin's start.
        const float* cg = t.cos_gamma.data();
        const float zb = std::clamp((1.0f - z) * (0.5f * float(kZBins)), 0.0f, float(kZBins));
        i = t.z_start[size_t(zb)];
        const size_t last = t.cos_gamma.size() - 2;
        while (i < last && cg[i + 1] >= z) ++i;
        if (t.rotational && t.intensity[i] == t.intensity[i + 1]) {  // flat interval: no offset needed
            w = 0;
            return;
        }
        const float s = rho * t.cos_gamma[i] - z * t.sin_gamma[i];
        const float width = t.gamma_width[i];
        float delta;
        if (width <= 0.25f && s <= 0.25f) {
            const float s2 = s * s;
            delta = s * (1.0f + s2 * (1.0f / 6 + s2 * (3.0f / 40 + s2 * (5.0f / 112))));
        } else {
            delta = std::atan2(s, z * t.cos_gamma[i] + rho * t.sin_gamma[i]);
        }
        w = std::clamp(delta / width, 0.0f, 1.0f);
    }
    // The spacing of evenly spaced angles (to within float rounding), or 0.
    static float even_step(const std::vector<float>& a) {
        const float step = (a.back() - a.front()) / float(a.size() - 1);
        for (size_t i = 0; i < a.size(); ++i)
            if (std::fabs(a[i] - (a.front() + step * float(i))) > 1e-4f * step) return 0.0f;
        return step;
    }
    static float dot3(const float* a, const float* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
    // i with axis[i] <= x <= axis[i + 1] and the weight of i + 1. Evenly spaced axes (step > 0)
    // find the interval by division; a neighbour interval at a sample gives the same value.
    static void bracket(const std::vector<float>& axis, float step, float x, size_t& i, float& t) {
        if (step > 0) {
            const float f = x / step;
            i = f > 0 ? std::min(size_t(f), axis.size() - 2) : 0;
        } else {
            size_t hi = size_t(std::upper_bound(axis.begin(), axis.end(), x) - axis.begin());
            if (hi == 0) hi = 1;
            if (hi >= axis.size()) hi = axis.size() - 1;
            i = hi - 1;
        }
        const size_t hi = i + 1;
        const float span = axis[hi] - axis[i];
        t = span > 0 ? std::clamp((x - axis[i]) / span, 0.0f, 1.0f) : 0.0f;
    }
    std::vector<Table> tables_;
};

}  // namespace ilp::plugin
