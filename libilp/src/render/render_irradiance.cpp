// Linear pictures: the design's irradiance through the estimator at every pixel, and the goal
// evaluated on the goal's own terms (region target, painted colour, or the known lights).
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "geometry/measured_side.hpp"
#include "ilp/error.hpp"
#include "ilp/column_source.hpp"
#include "ilp/estimator.hpp"
#include "ilp/render.hpp"
#include "ilp/scene.hpp"
#include "render/renderer_impl.hpp"

namespace ilp {
namespace render {

std::vector<Rgb> irradiance_at(const std::vector<SensorPoint>& points, const std::vector<Light>& lights,
                               RadianceEstimator& estimator, const Progress& progress,
                               const std::string& stage, const std::vector<Luminaire>& luminaires) {
    std::vector<Rgb> out(points.size(), Rgb(0.0f));
    if (points.empty() || lights.empty()) {
        progress.report(stage, 1.0);
        return out;
    }
    const bool profiled = uses_luminaires(lights);
    std::vector<LightEmission> emission;
    ColumnSource source(estimator, points);
    if (profiled) {
        emission = design_emission(lights, luminaires);
        source = source.with_profiles(luminaire_profiles(luminaires));
    }
    // 32 lights × 32768 points × 3 floats = 12 MB per block: big enough to keep an estimator's
    // threads busy, small enough to bound memory and to poll for cancellation often.
    constexpr size_t kLights = 32, kPoints = 32768;
    std::vector<Vec3> positions(lights.size());
    for (size_t l = 0; l < lights.size(); ++l) positions[l] = lights[l].position;
    std::vector<float> block(kLights * kPoints * 3);
    const size_t total = ((points.size() + kPoints - 1) / kPoints) * ((lights.size() + kLights - 1) / kLights);
    size_t done = 0;
    for (size_t s0 = 0; s0 < points.size(); s0 += kPoints) {
        const size_t s1 = std::min(points.size(), s0 + kPoints), ns = s1 - s0;
        for (size_t l0 = 0; l0 < lights.size(); l0 += kLights) {
            progress.check();
            const size_t l1 = std::min(lights.size(), l0 + kLights);
            if (profiled)
                source.emission_columns(positions.data() + l0, emission.data() + l0, l1 - l0, s0, s1, block.data());
            else
                source.columns(positions.data() + l0, l1 - l0, s0, s1, block.data());
            for (size_t l = l0; l < l1; ++l) {
                const Rgb flux = lights[l].flux;
                const float* e = block.data() + (l - l0) * ns * 3;
                for (size_t s = 0; s < ns; ++s)
                    for (int c = 0; c < 3; ++c) out[s0 + s][c] += flux[c] * e[s * 3 + c];
            }
            progress.report(stage, double(++done) / double(total));
        }
    }
    return out;
}

std::vector<Light> ground_truth_lights(const Goal& goal, Vec3 up) {
    std::vector<Light> lights;
    for (const auto& g : goal.lights) {
        Light l;
        l.position = g.position;
        l.flux = g.flux;
        if (g.luminaire >= 0) {
            const Luminaire& lu = goal.luminaires.at(size_t(g.luminaire));
            l.luminaire = lu.name;
            l.aim = g.aim ? *g.aim : luminaire_aim(lu, up);
        }
        lights.push_back(l);
    }
    return lights;
}

}  // namespace render

namespace {

LinearImage empty_image(const SurfaceBuffer& s) {
    LinearImage img;
    img.width = s.width;
    img.height = s.height;
    img.pixels.assign(s.size(), Rgb(0.0f));
    img.valid.assign(s.size(), 0);
    return img;
}

}  // namespace

LinearImage render_irradiance(const Renderer& renderer, const SurfaceBuffer& surfaces,
                              const std::vector<Light>& lights, RadianceEstimator& estimator,
                              const Progress& progress, const std::vector<Luminaire>& luminaires) {
    LinearImage img = empty_image(surfaces);
    std::vector<SensorPoint> points;
    std::vector<size_t> pixel;
    const float off = renderer.surface_offset();
    for (size_t i = 0; i < surfaces.size(); ++i) {
        if (!surfaces.hit(i)) continue;
        points.push_back({surfaces.position[i] + surfaces.normal[i] * off, surfaces.normal[i]});
        pixel.push_back(i);
    }
    std::vector<Rgb> e = ilp::render::irradiance_at(points, lights, estimator, progress, "render", luminaires);
    for (size_t k = 0; k < pixel.size(); ++k) {
        img.pixels[pixel[k]] = e[k];
        img.valid[pixel[k]] = 1;
    }
    return img;
}

LinearImage render_goal(const Renderer& renderer, const SurfaceBuffer& surfaces, const Goal& goal,
                        RadianceEstimator* estimator, const Progress& progress) {
    const Scene& scene = renderer.scene();
    LinearImage img = empty_image(surfaces);
    const bool painted = goal.kind == GoalKind::Painted;
    if (painted && !scene.has_vertex_colors())
        throw Error(goal.source, 0, "a painted goal needs a scene with vertex colours");
    if (goal.kind == GoalKind::GroundTruth && !estimator)
        throw Error(goal.source, 0, "picturing a ground-truth goal needs an estimator");

    // Triangle -> first region selecting it (the region whose target a sensor there would carry).
    std::vector<int32_t> region_of(scene.triangle_count(), -1);
    const auto& colors = scene.vertex_colors();
    for (size_t r = 0; r < goal.regions.size(); ++r) {
        std::vector<uint32_t> tris;
        try {
            tris = goal.regions[r].select.select(scene, "regions[" + std::to_string(r) + "]");
        } catch (const Error& e) {
            throw Error(goal.source, 0, e.what());
        }
        for (uint32_t t : tris) {
            if (region_of[t] >= 0) continue;
            if (painted && goal.unpainted) {
                bool skip = false;
                for (uint32_t v : scene.triangles()[t].v) skip = skip || colors[v] == *goal.unpainted;
                if (skip) continue;
            }
            region_of[t] = int32_t(r);
        }
    }

    // Measured sides, decided exactly as the sensor sampler decides them, for the triangles seen.
    std::vector<std::vector<uint32_t>> seen(goal.regions.size());
    {
        std::vector<uint8_t> mark(scene.triangle_count(), 0);
        for (size_t i = 0; i < surfaces.size(); ++i) {
            if (!surfaces.hit(i)) continue;
            const uint32_t t = uint32_t(surfaces.triangle[i]);
            if (region_of[t] < 0 || mark[t]) continue;
            mark[t] = 1;
            seen[size_t(region_of[t])].push_back(t);
        }
    }
    std::vector<Vec3> measured(scene.triangle_count(), Vec3{});
    for (size_t r = 0; r < goal.regions.size(); ++r) {
        if (seen[r].empty()) continue;
        ilp::geometry::SideResolver sides(scene, goal.regions[r].select);
        sides.prepare(seen[r], [&]() -> const geometry::RayScene& { return renderer.impl().rays; });
        for (uint32_t t : seen[r]) measured[t] = sides.normal(t);
    }

    std::vector<SensorPoint> points;  // ground truth only
    std::vector<size_t> pixel;
    const float off = renderer.surface_offset();
    for (size_t i = 0; i < surfaces.size(); ++i) {
        if (!surfaces.hit(i)) continue;
        const uint32_t t = uint32_t(surfaces.triangle[i]);
        const int32_t r = region_of[t];
        if (r < 0 || dot(measured[t], surfaces.normal[i]) <= 0) continue;  // not the measured side
        img.valid[i] = 1;
        if (goal.kind == GoalKind::Regions || goal.kind == GoalKind::Requirements) {
            img.pixels[i] = goal.regions[size_t(r)].target;
        } else if (painted) {
            const Triangle& tri = scene.triangles()[t];
            const float b1 = surfaces.u[i], b2 = surfaces.v[i], b0 = 1.0f - b1 - b2;
            for (int c = 0; c < 3; ++c)
                img.pixels[i][c] = (colors[tri.v[0]][c] * b0 + colors[tri.v[1]][c] * b1 +
                                    colors[tri.v[2]][c] * b2) * goal.paint_scale;
        } else {
            points.push_back({surfaces.position[i] + surfaces.normal[i] * off, surfaces.normal[i]});
            pixel.push_back(i);
        }
    }
    if (goal.kind == GoalKind::GroundTruth) {
        const std::vector<Light> lights = ilp::render::ground_truth_lights(goal, renderer.scene().up());
        std::vector<Rgb> e =
            ilp::render::irradiance_at(points, lights, *estimator, progress, "render goal", goal.luminaires);
        for (size_t k = 0; k < pixel.size(); ++k) img.pixels[pixel[k]] = e[k];
    }
    return img;
}

}  // namespace ilp
