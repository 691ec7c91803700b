#include "path_sharing.hpp"

#include <cmath>

#include "spatial_order.hpp"

namespace ilp::pathtrace {

SensorTiles group_sensors(const ilp_sensor_desc* sensors, size_t count, uint32_t tile_size) {
    SensorTiles tiles;
    std::vector<float> positions(3 * count);
    for (size_t i = 0; i < count; ++i)
        for (int c = 0; c < 3; ++c) positions[3 * i + c] = sensors[i].position[c];
    tiles.members = spatial_order(positions.data(), count);
    const size_t g = tile_size == 0 ? 1 : tile_size;
    for (size_t b = 0; b < count; b += g) tiles.begin.push_back(b);
    tiles.begin.push_back(count);
    return tiles;
}

uint64_t share_weights(const EmbreeScene& scene, const ilp_sensor_desc* sensors, const uint32_t* members,
                       size_t member_count, const std::vector<PathVertex>* const* vertices, const uint32_t* paths,
                       uint32_t batches, ShareWeights& out) {
    const size_t g = member_count, b = batches;
    std::vector<size_t> first(g + 1, 0);
    for (size_t m = 0; m < g; ++m) first[m + 1] = first[m] + paths[m];
    const size_t n = first[g];                    // the tile's paths
    std::vector<float> weights(g * n, 0.0f);  // [i][first[m] + p]
    RTCIntersectContext context;
    rtcInitIntersectContext(&context);
    uint64_t rays = 0;
    std::vector<double> geometry(g);
    for (size_t m = 0; m < g; ++m) {
        const std::vector<PathVertex>& list = *vertices[m];
        for (size_t k = 0; k < list.size(); ++k) {
            // Only a path's first vertex is shared: it is the one whose path differs from the
            // vertex before it.
            if (k > 0 && list[k - 1].path == list[k].path) continue;
            const PathVertex& y = list[k];
            double total = 0;
            for (size_t i = 0; i < g; ++i) {
                geometry[i] = 0;
                const ilp_sensor_desc& s = sensors[members[i]];
                const float dx = y.position[0] - s.position[0], dy = y.position[1] - s.position[1],
                            dz = y.position[2] - s.position[2];
                const float r2 = dx * dx + dy * dy + dz * dz;
                if (!(r2 > 0.0f)) continue;
                const float r = std::sqrt(r2);
                const float cos_s = (s.normal[0] * dx + s.normal[1] * dy + s.normal[2] * dz) / r;
                const float cos_y = -(y.normal[0] * dx + y.normal[1] * dy + y.normal[2] * dz) / r;
                if (!(cos_s > 0.0f) || !(cos_y > 0.0f)) continue;
                if (i != m) {  // m reached y by a ray: it sees y
                    if (!unoccluded(scene.handle(), context, s.position, dx / r, dy / r, dz / r, 1e-5f,
                                    r * (1.0f - 1e-4f), rays))
                        continue;
                }
                geometry[i] = double(cos_s) * double(cos_y) / double(r2);
                total += double(paths[i]) * geometry[i];
            }
            const size_t column = first[m] + y.path;
            if (!(total > 0.0)) {
                // Only where rounding put y exactly edge-on to its own sensor: that sensor keeps
                // its path, as the unshared estimator does (B / n_m: the estimate divides by B).
                weights[m * n + column] = static_cast<float>(double(b) / double(paths[m]));
                continue;
            }
            for (size_t i = 0; i < g; ++i)
                weights[i * n + column] = static_cast<float>(double(b) * geometry[i] / total);
        }
    }
    out.begin.assign(1, 0);
    out.path.clear();
    out.weight.clear();
    for (size_t i = 0; i < g; ++i) {
        for (size_t col = 0; col < n; ++col)
            if (weights[i * n + col] != 0.0f) {
                out.path.push_back(static_cast<uint32_t>(col));
                out.weight.push_back(weights[i * n + col]);
            }
        out.begin.push_back(static_cast<uint32_t>(out.path.size()));
    }
    return rays;
}

}  // namespace ilp::pathtrace
