// Linear pictures -> what a designer looks at: exposure from the goal, sRGB, a grey fallback for
// surfaces without a value, a diverging error map and the light markers.
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "ilp/error.hpp"
#include "ilp/render.hpp"
#include "ilp/scene.hpp"
#include "render/legend.hpp"
#include "render/raster.hpp"

namespace ilp {

using namespace render;

namespace {

const Rgb kBackground{0.10f, 0.11f, 0.13f};

float channel_mean(Rgb c) { return (c.r + c.g + c.b) / 3.0f; }

// Linear below 0.8, then a soft shoulder to 1, so hot spots under a light keep some shape
// instead of clipping flat.
float shoulder(float x) {
    if (x <= 0.8f) return std::max(x, 0.0f);
    return 0.8f + 0.2f * (1.0f - std::exp(-(x - 0.8f) / 0.2f));
}

Rgb display(Rgb linear_over_white) {
    return {srgb_encode(shoulder(linear_over_white.r)), srgb_encode(shoulder(linear_over_white.g)),
            srgb_encode(shoulder(linear_over_white.b))};
}

float percentile(std::vector<float> v, float p) {
    if (v.empty()) return 0.0f;
    const size_t k = size_t(std::clamp(p, 0.0f, 1.0f) * float(v.size() - 1) + 0.5f);
    std::nth_element(v.begin(), v.begin() + long(k), v.end());
    return v[k];
}

void check_same_size(const SurfaceBuffer& s, const LinearImage& img, const char* what) {
    if (img.width != s.width || img.height != s.height || img.pixels.size() != s.size() ||
        img.valid.size() != s.size())
        throw Error(std::string(what) + ": the linear image does not match the surface buffer");
}

// ColorBrewer RdBu (11 classes), blue = negative: a diverging map with a neutral light centre
// that reads the same for colour-blind viewers (blue/red, not green/red).
const float kRdBu[11][3] = {{5, 48, 97},     {33, 102, 172},  {67, 147, 195},  {146, 197, 222},
                            {209, 229, 240}, {247, 247, 247}, {253, 219, 199}, {244, 165, 130},
                            {214, 96, 77},   {178, 24, 43},   {103, 0, 31}};

}  // namespace

Rgb error_colour(float t) {
    if (!std::isfinite(t)) t = 0;
    const float x = (std::clamp(t, -1.0f, 1.0f) + 1.0f) * 5.0f;  // 0..10
    const int i = std::min(int(x), 9);
    const float f = x - float(i);
    Rgb c;
    for (int k = 0; k < 3; ++k) c[k] = (kRdBu[i][k] * (1 - f) + kRdBu[i + 1][k] * f) / 255.0f;
    return c;
}

Rgb error_zero_colour() { return error_colour(0.0f); }

float exposure_white(const SensorSet& sensors, float p) {
    std::vector<float> v;
    v.reserve(sensors.size());
    for (const auto& s : sensors) v.push_back(channel_mean(s.target));
    const float level = percentile(std::move(v), p);
    return level > 0 && std::isfinite(level) ? level / 0.7f : 1.0f;
}

Image tone_map(const Scene& scene, const SurfaceBuffer& surfaces, const LinearImage& image,
               const ToneMapOptions& o) {
    check_same_size(surfaces, image, "tone_map");
    const float white = o.white > 0 && std::isfinite(o.white) ? o.white : 1.0f;
    Image img(surfaces.width, surfaces.height, kBackground);
    for (size_t i = 0; i < surfaces.size(); ++i) {
        if (!surfaces.hit(i)) continue;
        Rgb d;
        if (image.valid[i]) {
            Rgb e = image.pixels[i];
            const Rgb a = o.shade_by_albedo ? scene.albedo(size_t(surfaces.triangle[i])) : Rgb(1.0f);
            d = display({e.r * a.r / white, e.g * a.g / white, e.b * a.b / white});
        } else {
            d = Rgb(0.13f + 0.17f * surfaces.facing[i]);  // no value here: dark neutral grey, shaded
        }
        const Colour8 c = to8(d);
        img.set(int(i % size_t(img.width)), int(i / size_t(img.width)), c.r, c.g, c.b);
    }
    if (!o.legend) return img;
    LegendSpec spec;
    spec.title = o.title;
    spec.note = o.shade_by_albedo ? "irradiance x albedo" : "irradiance";
    spec.unit = o.unit;
    spec.lo = 0;
    spec.hi = 2.0f * white;
    spec.colour = [white](float v) { return display(Rgb(v / white)); };
    return with_legend(img, spec);
}

Image error_map(const SurfaceBuffer& surfaces, const LinearImage& result, const LinearImage& goal,
                const ErrorMapOptions& o, float* used_scale) {
    check_same_size(surfaces, result, "error_map (result)");
    check_same_size(surfaces, goal, "error_map (goal)");
    std::vector<float> err(surfaces.size(), 0.0f), abs_err, level;
    for (size_t i = 0; i < surfaces.size(); ++i) {
        if (!goal.valid[i] || !result.valid[i]) continue;
        err[i] = channel_mean(result.pixels[i]) - channel_mean(goal.pixels[i]);
        abs_err.push_back(std::fabs(err[i]));
        level.push_back(std::fabs(channel_mean(goal.pixels[i])));
    }
    float scale = o.scale;
    if (!(scale > 0) || !std::isfinite(scale)) {
        // The 98th percentile so one hot spot under a light does not wash out the rest, but no
        // less than 2 % of the goal so that a near-perfect design is not shown as noise.
        const float floor_level = 0.02f * percentile(level, 0.9f);
        scale = nice_ceil(std::max(percentile(abs_err, 0.98f), floor_level));
    }
    if (used_scale) *used_scale = scale;
    Image img(surfaces.width, surfaces.height, kBackground);
    for (size_t i = 0; i < surfaces.size(); ++i) {
        if (!surfaces.hit(i)) continue;
        const bool has = goal.valid[i] && result.valid[i];
        const Rgb d = has ? error_colour(err[i] / scale) : Rgb(0.14f + 0.20f * surfaces.facing[i]);
        const Colour8 c = to8(d);
        img.set(int(i % size_t(img.width)), int(i / size_t(img.width)), c.r, c.g, c.b);
    }
    if (!o.legend) return img;
    LegendSpec spec;
    spec.title = o.title;
    spec.note = "blue: too dark  red: too bright";
    spec.unit = o.unit;
    spec.lo = -scale;
    spec.hi = scale;
    spec.signed_labels = true;
    spec.colour = [scale](float v) { return error_colour(v / scale); };
    return with_legend(img, spec);
}

void draw_light_markers(Image& image, const Renderer& renderer, const Camera& camera,
                        const std::vector<Light>& lights) {
    if (image.width != camera.width || image.height < camera.height)
        throw Error("draw_light_markers: the picture is not the camera's size");
    const int w = camera.width, h = camera.height;
    const float radius = std::max(4.0f, float(std::min(w, h)) / 90.0f);
    const int s = w >= 560 ? 2 : 1;
    const Colour8 black{0, 0, 0};
    // Markers may not spill into the legend strip below the picture.
    Image view(w, h);
    std::copy(image.rgb.begin(), image.rgb.begin() + long(size_t(w) * size_t(h) * 3), view.rgb.begin());
    for (size_t l = 0; l < lights.size(); ++l) {
        const ProjectedPoint p = project(camera, lights[l].position);
        if (!p.in_front || p.x < -radius || p.y < -radius || p.x > float(w) + radius || p.y > float(h) + radius)
            continue;
        const Rgb f = lights[l].flux;
        const float m = std::max({f.r, f.g, f.b});
        // The light's own colour, brightened so that a dim warm light still reads as a light.
        Rgb c = m > 0 ? Rgb(f.r / m, f.g / m, f.b / m) : Rgb(1.0f);
        c = {0.35f + 0.65f * c.r, 0.35f + 0.65f * c.g, 0.2f + 0.6f * c.b};
        const Colour8 fill = to8(c);
        // A luminaire's aim: an arrow along its projection, or a dot at the centre when it points
        // along the view (a downlight in the plan).
        bool aim_dot = false;
        const Vec3 aim = lights[l].aim;
        if (!lights[l].luminaire.empty() && length(aim) > 0) {
            const Vec3 extent = renderer.scene().bounds().extent();
            const float arm = std::max({extent.x, extent.y, extent.z}) / 25.0f;
            const ProjectedPoint q = project(camera, lights[l].position + normalize(aim) * arm);
            const float dx = q.x - p.x, dy = q.y - p.y, len = std::sqrt(dx * dx + dy * dy);
            if (q.in_front && len > 1.5f * radius) {
                const float ux = dx / len, uy = dy / len, head = radius * 0.9f;
                draw_line(view, p.x, p.y, q.x, q.y, 3.0f, black);
                draw_line(view, q.x, q.y, q.x - head * (ux - 0.6f * uy), q.y - head * (uy + 0.6f * ux), 3.0f, black);
                draw_line(view, q.x, q.y, q.x - head * (ux + 0.6f * uy), q.y - head * (uy - 0.6f * ux), 3.0f, black);
                draw_line(view, p.x, p.y, q.x, q.y, 1.5f, fill);
            } else {
                aim_dot = true;
            }
        }
        if (renderer.visible(camera, lights[l].position)) {
            fill_disc(view, p.x, p.y, radius + 1.5f, black);
            fill_disc(view, p.x, p.y, radius, fill);
        } else {
            draw_ring(view, p.x, p.y, radius, 3.5f, black);
            draw_ring(view, p.x, p.y, radius, 1.5f, fill);
            const float r = radius * 0.6f;
            draw_line(view, p.x - r, p.y - r, p.x + r, p.y + r, 1.5f, fill);
            draw_line(view, p.x - r, p.y + r, p.x + r, p.y - r, 1.5f, fill);
        }
        if (aim_dot) fill_disc(view, p.x, p.y, std::max(1.5f, radius * 0.35f), black);
        draw_label(view, int(p.x + radius + 3), int(p.y - radius - text_height(s) + 2),
                   std::to_string(l + 1), {255, 255, 255}, s);
    }
    std::copy(view.rgb.begin(), view.rgb.end(), image.rgb.begin());
}

}  // namespace ilp
