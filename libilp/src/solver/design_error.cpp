// design_error: the error of any set of lights, recomputed through the estimator, so that a
// method's own bookkeeping is never what judges it.
#include <cmath>
#include <string>

#include "ilp/design.hpp"
#include "ilp/error.hpp"
#include "ilp/column_source.hpp"
#include "ilp/solver.hpp"

namespace ilp {

double design_error(const SensorSet& sensors, const std::vector<Light>& lights,
                    const ColumnSource& source) {
    if (sensors.empty()) throw Error("design_error: the sensor set is empty");
    source.require_sensors(sensors, "design_error");
    const size_t ns = sensors.size();
    std::vector<double> result(3 * ns, 0.0);
    std::vector<float> e(3 * ns);
    for (const Light& l : lights) {
        source.columns(&l.position, 1, e.data());
        for (size_t i = 0; i < ns; ++i)
            for (int c = 0; c < 3; ++c) result[3 * i + c] += double(l.flux[c]) * e[3 * i + c];
    }
    double num = 0, den = 0;
    for (size_t i = 0; i < ns; ++i)
        for (int c = 0; c < 3; ++c) {
            double w = sensors[i].weight, y = sensors[i].target[c], d = result[3 * i + c] - y;
            num += w * d * d;
            den += w * y * y;
        }
    if (!(den > 0)) throw Error("design_error: every target is zero, so a relative error is undefined");
    return 100.0 * std::sqrt(num / den);
}

}  // namespace ilp
