// Isolux lines: marching squares on analytic fields (one point light over a plane gives circles
// of known radius), holes in the raster, saddles, and the plan's levels.
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "render/isolines.hpp"
#include "render/isolux_plan.hpp"

using ilp::render::IsoSegment;
using ilp::render::isolines;

namespace {

constexpr double kIsoPi = 3.14159265358979323846;

// E at horizontal distance r from the foot of a light of intensity I at height h.
double iso_point_light(double i, double h, double x, double y) {
    const double d2 = x * x + y * y + h * h;
    return i * h / (d2 * std::sqrt(d2));
}

}  // namespace

TEST_CASE("isolines: the isolux line of a point light over a plane is the circle r = sqrt((I h / E)^(2/3) - h^2)") {
    const double I = 1000, h = 2.0, dx = 0.05;
    const size_t n = 161;  // -4 .. 4 m
    std::vector<double> f(n * n);
    for (size_t iy = 0; iy < n; ++iy)
        for (size_t ix = 0; ix < n; ++ix) f[iy * n + ix] = iso_point_light(I, h, -4 + double(ix) * dx, -4 + double(iy) * dx);
    for (double level : {30.0, 50.0, 100.0}) {
        const double r = std::sqrt(std::pow(I * h / level, 2.0 / 3.0) - h * h);
        const std::vector<IsoSegment> segs = isolines(f, n, n, level, -4, -4, dx, dx);
        REQUIRE(!segs.empty());
        double worst = 0, length = 0;
        for (const IsoSegment& s : segs) {
            worst = std::max({worst, std::fabs(std::hypot(s.x0, s.y0) - r), std::fabs(std::hypot(s.x1, s.y1) - r)});
            length += std::hypot(s.x1 - s.x0, s.y1 - s.y0);
        }
        MESSAGE("E " << level << " lx: r " << r << " m, worst radial deviation " << worst << " m, length "
                     << length << " vs " << 2 * kIsoPi * r);
        CHECK(worst < 2e-3 * r);
        CHECK(length == doctest::Approx(2 * kIsoPi * r).epsilon(2e-3));
        // Closed: every segment end meets another segment's end.
        size_t open = 0;
        for (size_t a = 0; a < segs.size(); ++a)
            for (int end = 0; end < 2; ++end) {
                const double x = end ? segs[a].x1 : segs[a].x0, y = end ? segs[a].y1 : segs[a].y0;
                bool met = false;
                for (size_t b = 0; b < segs.size() && !met; ++b)
                    met = b != a && ((std::hypot(segs[b].x0 - x, segs[b].y0 - y) < 1e-9) ||
                                     (std::hypot(segs[b].x1 - x, segs[b].y1 - y) < 1e-9));
                open += !met;
            }
        CHECK(open == 0);
    }
    // A level above the peak (I / h^2 = 250 lx) has no line.
    CHECK(isolines(f, n, n, 260.0, -4, -4, dx, dx).empty());
}

TEST_CASE("isolines: squares touching a NaN are skipped, a saddle gives two segments") {
    const size_t n = 41;
    const double dx = 0.1;
    std::vector<double> f(n * n);
    for (size_t iy = 0; iy < n; ++iy)
        for (size_t ix = 0; ix < n; ++ix) f[iy * n + ix] = iso_point_light(1000, 2, -2 + double(ix) * dx, -2 + double(iy) * dx);
    for (size_t iy = 0; iy < n; ++iy)
        for (size_t ix = 0; ix < n / 2; ++ix) f[iy * n + ix] = std::numeric_limits<double>::quiet_NaN();  // x < 0: none
    const std::vector<IsoSegment> half = isolines(f, n, n, 100.0, -2, -2, dx, dx);
    REQUIRE(!half.empty());
    for (const IsoSegment& s : half) CHECK(std::min(s.x0, s.x1) >= -1e-12);
    // The saddle z = x y on one square centred at 0: corners -1, +1, -1, +1 around it.
    const std::vector<double> saddle = {1, -1, -1, 1};  // (0,0) (1,0) / (0,1) (1,1)
    const std::vector<IsoSegment> two = isolines(saddle, 2, 2, 0.5, 0, 0, 1, 1);
    CHECK(two.size() == 2);
    const std::vector<IsoSegment> two_low = isolines(saddle, 2, 2, -0.5, 0, 0, 1, 1);
    CHECK(two_low.size() == 2);
}

TEST_CASE("isolux plan: levels are a round step around Em, Em among them") {
    using ilp::render::isolux_levels;
    const std::vector<double> a = isolux_levels(500, 900);
    REQUIRE(!a.empty());
    CHECK(a.front() == doctest::Approx(100));
    CHECK(a.back() == doctest::Approx(900));
    CHECK(std::count(a.begin(), a.end(), 500.0) == 1);
    const std::vector<double> b = isolux_levels(750, 1200);
    CHECK(std::find(b.begin(), b.end(), 750.0) != b.end());
    CHECK(b.size() <= 13);
    const std::vector<double> c = isolux_levels(100, 100000);
    CHECK(c.size() <= 13);
    CHECK(std::find(c.begin(), c.end(), 100.0) != c.end());
}
