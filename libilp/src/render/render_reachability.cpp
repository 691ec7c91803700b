// The reachability picture: which parts of the goal light from the admissible space can reach.
#include <algorithm>

#include "ilp/admissible_space.hpp"
#include "ilp/render.hpp"
#include "ilp/sensor.hpp"
#include "render/raster.hpp"

namespace ilp {

Image render_reachability(const Renderer& renderer, const SurfaceBuffer& surfaces, const LinearImage& goal,
                          const AdmissibleSpace& space) {
    using namespace render;
    Image img(surfaces.width, surfaces.height);
    const float offset = renderer.surface_offset();
    size_t reachable = 0, unreachable = 0;
    for (int y = 0; y < surfaces.height; ++y)
        for (int x = 0; x < surfaces.width; ++x) {
            const size_t i = size_t(y) * size_t(surfaces.width) + size_t(x);
            if (!surfaces.hit(i)) {
                img.set(x, y, 255, 255, 255);
                continue;
            }
            const float shade = 0.55f + 0.45f * surfaces.facing[i];
            if (!goal.valid[i]) {
                const uint8_t g = uint8_t(std::clamp(90.0f + 110.0f * shade, 0.0f, 255.0f));
                img.set(x, y, g, g, g);
                continue;
            }
            Sensor s;
            s.normal = surfaces.normal[i];
            s.position = surfaces.position[i] + s.normal * offset;
            if (space.faces_admissible(s)) {
                ++reachable;
                img.set(x, y, uint8_t(110 * shade), uint8_t(215 * shade), uint8_t(120 * shade));
            } else {
                ++unreachable;
                img.set(x, y, uint8_t(235 * shade), uint8_t(40 * shade), uint8_t(200 * shade));
            }
        }
    const size_t goal_px = reachable + unreachable;
    const int pct = goal_px ? int(100.0 * double(unreachable) / double(goal_px) + 0.5) : 0;
    draw_label(img, 6, 6, "goal: green reachable, magenta unreachable (" + std::to_string(pct) + " % of goal pixels)",
               {255, 255, 255}, 1);
    return img;
}

}  // namespace ilp
