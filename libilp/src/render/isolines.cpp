// Marching squares (isolines.hpp).
#include "render/isolines.hpp"

#include <cmath>

namespace ilp::render {

std::vector<IsoSegment> isolines(const std::vector<double>& values, size_t nx, size_t ny, double level, double ox,
                                 double oy, double dx, double dy) {
    std::vector<IsoSegment> out;
    if (nx < 2 || ny < 2 || values.size() < nx * ny) return out;
    for (size_t iy = 0; iy + 1 < ny; ++iy)
        for (size_t ix = 0; ix + 1 < nx; ++ix) {
            // Corners counter-clockwise from (ix, iy): a, b = +x, c = +x+y, d = +y.
            const double v[4] = {values[iy * nx + ix], values[iy * nx + ix + 1], values[(iy + 1) * nx + ix + 1],
                                 values[(iy + 1) * nx + ix]};
            const double cx[4] = {0, 1, 1, 0}, cy[4] = {0, 0, 1, 1};
            if (std::isnan(v[0]) || std::isnan(v[1]) || std::isnan(v[2]) || std::isnan(v[3])) continue;
            bool above[4];
            for (int k = 0; k < 4; ++k) above[k] = v[k] >= level;
            // Edge e joins corners e and e + 1 (mod 4): bottom, right, top, left.
            double ex[4], ey[4];
            bool cut[4];
            int cuts = 0;
            for (int e = 0; e < 4; ++e) {
                const int p = e, q = (e + 1) % 4;
                cut[e] = above[p] != above[q];
                if (!cut[e]) continue;
                ++cuts;
                const double t = (level - v[p]) / (v[q] - v[p]);
                ex[e] = ox + (double(ix) + cx[p] + t * (cx[q] - cx[p])) * dx;
                ey[e] = oy + (double(iy) + cy[p] + t * (cy[q] - cy[p])) * dy;
            }
            auto add = [&](int e, int f) { out.push_back({ex[e], ey[e], ex[f], ey[f]}); };
            if (cuts == 2) {
                int e = -1, f = -1;
                for (int k = 0; k < 4; ++k)
                    if (cut[k]) (e < 0 ? e : f) = k;
                add(e, f);
            } else if (cuts == 4) {
                // A saddle: a and c on one side, b and d on the other. When the centre is on a's
                // side, a and c connect through it and the lines cut off b and d; else a and c.
                const double centre = 0.25 * (v[0] + v[1] + v[2] + v[3]);
                if ((centre >= level) == above[0]) {
                    add(0, 1);  // around b
                    add(2, 3);  // around d
                } else {
                    add(3, 0);  // around a
                    add(1, 2);  // around c
                }
            }
        }
    return out;
}

}  // namespace ilp::render
