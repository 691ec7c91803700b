// Sensors as an ASCII PLY point cloud: readable by MeshLab/CloudCompare/Blender and by a human.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "ilp/error.hpp"
#include "ilp/output.hpp"

namespace ilp {

void write_sensors_ply(const std::string& path, const SensorSet& sensors,
                       const std::vector<Rgb>& values, float scale) {
    if (values.size() != sensors.size())
        throw Error(path, 0, "sensor PLY: " + std::to_string(values.size()) + " values for " +
                                 std::to_string(sensors.size()) + " sensors");
    if (!(scale >= 0.0f) || !std::isfinite(scale))
        throw Error(path, 0, "sensor PLY: the colour scale must be a finite number >= 0");
    float max_value = 0.0f;
    for (size_t i = 0; i < values.size(); ++i)
        for (int c = 0; c < 3; ++c) {
            if (!std::isfinite(values[i][c]))
                throw Error(path, 0, "sensor PLY: sensor " + std::to_string(i) + " has a non-finite value");
            max_value = std::max(max_value, values[i][c]);
        }
    const float s = scale > 0.0f ? scale : max_value;

    std::string out;
    out.reserve(128 + sensors.size() * 72);
    out += "ply\nformat ascii 1.0\ncomment libilp sensors";
    char buf[256];
    std::snprintf(buf, sizeof buf, " (colour = value / %g, clamped)\n", static_cast<double>(s));
    out += buf;
    out += "element vertex " + std::to_string(sensors.size()) + "\n";
    out += "property float x\nproperty float y\nproperty float z\n"
           "property float nx\nproperty float ny\nproperty float nz\n"
           "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
    for (size_t i = 0; i < sensors.size(); ++i) {
        const Sensor& p = sensors[i];
        int rgb[3];
        for (int c = 0; c < 3; ++c) {
            const float v = s > 0.0f ? std::clamp(values[i][c] / s, 0.0f, 1.0f) : 0.0f;
            rgb[c] = static_cast<int>(std::lround(v * 255.0f));
        }
        std::snprintf(buf, sizeof buf, "%.9g %.9g %.9g %.6g %.6g %.6g %d %d %d\n", p.position.x,
                      p.position.y, p.position.z, p.normal.x, p.normal.y, p.normal.z, rgb[0],
                      rgb[1], rgb[2]);
        out += buf;
    }
    write_file_atomic(path, out);
}

}  // namespace ilp
