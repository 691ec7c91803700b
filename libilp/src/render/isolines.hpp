// Contour lines of a scalar field on a regular grid (marching squares): the isolux lines of a
// plan. Internal to libilp.
#pragma once
#include <cstddef>
#include <vector>

namespace ilp::render {

struct IsoSegment {
    double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
};

// The line where the field equals `level`, as segments (one or two per grid square it crosses).
// values[iy * nx + ix] is the field at (ox + ix * dx, oy + iy * dy); a NaN marks "no value" and
// every square touching one is skipped. Crossings are placed by linear interpolation along the
// square's edges; a saddle square is resolved by the mean of its four corners.
std::vector<IsoSegment> isolines(const std::vector<double>& values, size_t nx, size_t ny, double level, double ox,
                                 double oy, double dx, double dy);

}  // namespace ilp::render
