// Renderer internals shared by the render_*.cpp files: the Embree scene and the block-wise
// estimator loop that every irradiance picture and the report use.
#pragma once
#include <string>
#include <vector>

#include "geometry/ray_scene.hpp"
#include "ilp/design.hpp"
#include "ilp/estimator.hpp"
#include "ilp/goal.hpp"
#include "ilp/luminaire.hpp"
#include "ilp/progress.hpp"
#include "ilp/render.hpp"

namespace ilp {

// ILP_NO_EXPORT: a nested type takes the visibility of its exported class; its members are
// internals, not API.
struct ILP_NO_EXPORT Renderer::Impl {
    explicit Impl(const Scene& scene) : rays(scene) {}
    geometry::RayScene rays;
};

namespace render {

// Irradiance of `lights` (flux per channel) at `points`: one set_sensors(), then estimate() in
// blocks of lights × sensors so memory stays bounded and progress/cancel are polled. Lights that
// name a luminaire emit through its profile in `luminaires` (set_profiles, estimate_emission).
std::vector<Rgb> irradiance_at(const std::vector<SensorPoint>& points, const std::vector<Light>& lights,
                               RadianceEstimator& estimator, const Progress& progress,
                               const std::string& stage, const std::vector<Luminaire>& luminaires = {});

// The ground-truth goal's known lights as design lights (luminaire names and aims filled in;
// an aim "down" is -up).
std::vector<Light> ground_truth_lights(const Goal& goal, Vec3 up);

}  // namespace render
}  // namespace ilp
