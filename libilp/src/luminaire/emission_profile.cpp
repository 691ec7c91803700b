// EmissionProfile lookups and checks (emission.hpp), and the default "no profiles" answers of
// RadianceEstimator.
#include <algorithm>
#include <cmath>
#include <string>

#include "ilp/emission.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"

namespace ilp {
namespace {

constexpr double kEmissionPi = 3.14159265358979323846;

// Index i with axis[i] <= x <= axis[i + 1] and the weight of axis[i + 1].
void bracket(const std::vector<float>& axis, float x, size_t& i, float& t) {
    const auto it = std::upper_bound(axis.begin(), axis.end(), x);
    size_t hi = size_t(it - axis.begin());
    if (hi == 0) hi = 1;
    if (hi >= axis.size()) hi = axis.size() - 1;
    i = hi - 1;
    const float span = axis[hi] - axis[i];
    t = span > 0 ? std::clamp((x - axis[i]) / span, 0.0f, 1.0f) : 0.0f;
}

}  // namespace

float EmissionProfile::at(float gamma_deg, float c_deg) const {
    const float g = std::clamp(gamma_deg, 0.0f, 180.0f);
    float c = std::fmod(c_deg, 360.0f);
    if (c < 0) c += 360.0f;
    size_t ig, ic;
    float tg, tc;
    bracket(gamma, g, ig, tg);
    bracket(c_planes, c, ic, tc);
    const size_t n = gamma.size();
    const float* r0 = intensity.data() + ic * n;
    const float* r1 = intensity.data() + (ic + 1) * n;
    const float a = r0[ig] + tg * (r0[ig + 1] - r0[ig]);
    const float b = r1[ig] + tg * (r1[ig + 1] - r1[ig]);
    return a + tc * (b - a);
}

float EmissionProfile::toward(Vec3 d, Vec3 nadir, Vec3 c0) const {
    // gamma from atan2 of the components along and across the nadir (well-conditioned near 0
    // and 180 degrees, where acos of the cosine loses digits), as the plugin SDK computes it.
    const Vec3 c90 = cross(c0, nadir);
    const float z = dot(d, nadir);
    const float x = dot(d, c0), y = dot(d, c90);
    const float gamma_deg = float(std::atan2(std::sqrt(double(x) * x + double(y) * y), double(z)) * 180.0 / kEmissionPi);
    const float c_deg = (x == 0 && y == 0) ? 0.0f : float(std::atan2(double(y), double(x)) * 180.0 / kEmissionPi);
    return at(gamma_deg, c_deg);
}

double EmissionProfile::integrated() const {
    // The exact integral of the bilinear interpolant: per C interval the trapezoid rule (the
    // interpolant is linear in C); per gamma interval the closed form of a linear function of
    // gamma against sin(gamma). (Averaging corners in cos(gamma) is not exact for a table that
    // is bilinear in gamma.)
    const size_t n = gamma.size();
    double total = 0;
    for (size_t ic = 0; ic + 1 < c_planes.size(); ++ic) {
        const double dc = (double(c_planes[ic + 1]) - c_planes[ic]) * kEmissionPi / 180.0;
        for (size_t ig = 0; ig + 1 < n; ++ig) {
            const double g0 = gamma[ig] * kEmissionPi / 180.0, g1 = gamma[ig + 1] * kEmissionPi / 180.0;
            const double band = std::cos(g0) - std::cos(g1);
            const double w1 = (std::sin(g1) - std::sin(g0)) / (g1 - g0) - std::cos(g1);
            const double w0 = band - w1;
            const double v0 = 0.5 * (double(intensity[ic * n + ig]) + intensity[(ic + 1) * n + ig]);
            const double v1 = 0.5 * (double(intensity[ic * n + ig + 1]) + intensity[(ic + 1) * n + ig + 1]);
            total += (w0 * v0 + w1 * v1) * dc;
        }
    }
    return total;
}

void EmissionProfile::validate(const char* what) const {
    const std::string w = what ? what : "emission profile";
    auto fail = [&](const std::string& why) { throw Error(w + ": " + why); };
    auto axis = [&](const std::vector<float>& a, float last, const char* name) {
        if (a.size() < 2) fail(std::string(name) + " needs at least 2 angles");
        if (a.front() != 0.0f || a.back() != last)
            fail(std::string(name) + " must run from 0 to " + std::to_string(int(last)) + " degrees");
        for (size_t i = 1; i < a.size(); ++i)
            if (!(a[i] > a[i - 1])) fail(std::string(name) + " angles must be strictly ascending");
    };
    axis(gamma, 180.0f, "gamma");
    axis(c_planes, 360.0f, "C");
    if (intensity.size() != gamma.size() * c_planes.size())
        fail("intensity table holds " + std::to_string(intensity.size()) + " values, expected " +
             std::to_string(gamma.size() * c_planes.size()));
    for (float v : intensity)
        if (!std::isfinite(v) || v < 0) fail("intensity values must be finite and >= 0");
    const size_t n = gamma.size();
    for (size_t g = 0; g < n; ++g)
        if (intensity[g] != intensity[(c_planes.size() - 1) * n + g])
            fail("the C = 360 plane must repeat the C = 0 plane");
}

LightEmission aimed_emission(uint32_t profile, Vec3 aim) {
    LightEmission e;
    e.profile = profile;
    e.nadir = normalize(aim);
    const Vec3 ref = std::fabs(e.nadir.x) > 0.9f ? Vec3{0, 1, 0} : Vec3{1, 0, 0};
    e.c0 = normalize(ref - e.nadir * dot(ref, e.nadir));
    return e;
}

void RadianceEstimator::set_profiles(const std::vector<EmissionProfile>&) {
    throw Error("estimator '" + info().name +
                "' has no emission profiles (capability emission-profiles): it can only estimate "
                "isotropic lights; choose an estimator that supports luminaires");
}

void RadianceEstimator::estimate_emission(const Vec3*, const LightEmission*, size_t, size_t, size_t,
                                          float*, float*) {
    set_profiles({});
}

}  // namespace ilp
