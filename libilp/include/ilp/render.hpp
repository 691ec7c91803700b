// Pictures of a design for a lighting designer: our own ray caster (primary visibility only,
// through Embree inside libilp) finds what each pixel sees; the irradiance there comes from the
// RadianceEstimator for the design's lights (not from blurred sensors), the goal from the Goal
// itself. Images stay linear (in the goal's unit) until tone_map / error_map turn them into
// 8-bit sRGB pictures with a legend, so tests and hosts can read the physics before display.
#pragma once
#include "ilp/export.hpp"
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ilp/design.hpp"
#include "ilp/goal.hpp"
#include "ilp/math.hpp"
#include "ilp/progress.hpp"
#include "ilp/sensor.hpp"

namespace ilp {

class Scene;
class RadianceEstimator;

struct Camera {
    Vec3 position{0, 0, 0};
    Vec3 look_at{0, 0, -1};
    Vec3 up{0, 1, 0};              // roughly up in the image; re-orthogonalised
    float fov_deg = 60.0f;         // vertical field of view (perspective)
    bool orthographic = false;
    float ortho_height = 1.0f;     // world extent of the image height (orthographic)
    int width = 640, height = 480;
    // Geometry above this height (measured along `cut_up`, scene units) is ignored, so that a
    // camera above the building sees the rooms with their ceilings cut away.
    std::optional<float> cut_height;
    Vec3 cut_up{0, 1, 0};
};

// A perspective "dollhouse" view: from above one corner of the bounds, looking at the centre,
// ceilings cut away at `cut_fraction` of the height, the whole scene in frame.
ILP_API Camera auto_camera(const Scene& scene, int width = 640, int height = 480, float cut_fraction = 0.9f);
// The architect's plan: orthographic along −up, geometry above `cut_fraction` of the way from
// the floor to the top of the bounds ignored. height = 0 follows the footprint's aspect ratio.
ILP_API Camera plan_camera(const Scene& scene, int width = 800, int height = 0, float cut_fraction = 0.9f);
// "px,py,pz,lx,ly,lz,fov" (fov in degrees, vertical) with the scene's up as the image up.
// Throws ilp::Error naming `context` and the field on malformed text.
ILP_API Camera parse_camera(const std::string& text, const Scene& scene, int width, int height,
                    const std::string& context = "--camera");

struct ProjectedPoint {
    float x = 0, y = 0;    // pixel coordinates, x right, y down, (0,0) = top-left corner
    float depth = 0;       // distance along the view direction
    bool in_front = false; // false when behind a perspective camera
};
ILP_API ProjectedPoint project(const Camera& camera, Vec3 point);

// What each pixel sees (pixel index = y * width + x).
struct SurfaceBuffer {
    int width = 0, height = 0;
    std::vector<int32_t> triangle;  // -1: nothing hit
    std::vector<Vec3> position;     // hit point
    std::vector<Vec3> normal;       // unit geometric normal turned towards the camera
    std::vector<float> facing;      // |cos| between the view ray and the surface
    std::vector<float> u, v;        // barycentrics of triangle vertices 1 and 2
    bool hit(size_t pixel) const { return triangle[pixel] >= 0; }
    size_t size() const { return triangle.size(); }
};

// A linear picture in the goal's unit; `valid` is 0 where the picture has no value (nothing hit,
// or no goal on that surface).
struct LinearImage {
    int width = 0, height = 0;
    std::vector<Rgb> pixels;
    std::vector<uint8_t> valid;
    Rgb at(int x, int y) const { return pixels[size_t(y) * size_t(width) + size_t(x)]; }
    bool valid_at(int x, int y) const { return valid[size_t(y) * size_t(width) + size_t(x)] != 0; }
};

// An 8-bit sRGB picture (rgb: 3 bytes per pixel, rows top to bottom).
struct ILP_API Image {
    int width = 0, height = 0;
    std::vector<uint8_t> rgb;
    Image() = default;
    Image(int w, int h, Rgb fill = Rgb(0.0f));
    void set(int x, int y, uint8_t r, uint8_t g, uint8_t b);
    const uint8_t* at(int x, int y) const { return &rgb[(size_t(y) * size_t(width) + size_t(x)) * 3]; }
};

// PNG through libpng, written with write_file_atomic.
ILP_API std::string encode_png(const Image& image);
ILP_API void write_png(const std::string& path, const Image& image,
               const std::vector<std::string>& protected_inputs = {});
ILP_API Image decode_png(const std::string& path);  // 8-bit RGB/RGBA/grey; for tests and tools

// Owns the ray-casting structure for one scene; const queries are thread-safe.
class ILP_API Renderer {
public:
    explicit Renderer(const Scene& scene);
    ~Renderer();
    Renderer(const Renderer&) = delete;
    Renderer& operator=(const Renderer&) = delete;

    const Scene& scene() const { return scene_; }
    SurfaceBuffer trace(const Camera& camera) const;
    // Whether `point` is seen by the camera (nothing in between, and not above the cut).
    bool visible(const Camera& camera, Vec3 point) const;
    // How far the estimator's points sit off the surface (towards the camera), scene units.
    float surface_offset() const { return offset_; }

    struct Impl;  // libilp-internal (the Embree scene)
    const Impl& impl() const { return *impl_; }

private:
    const Scene& scene_;
    std::unique_ptr<Impl> impl_;
    float offset_ = 1e-3f;
};

// Irradiance of `lights` at every hit pixel: one set_sensors() with all hit points (normal
// facing the camera), then estimate() in blocks of lights, scaled by each light's flux per
// channel. Replaces the estimator's sensors; the estimator must already know the scene. Lights
// that name a luminaire emit through its profile in `luminaires` (the goal's).
ILP_API LinearImage render_irradiance(const Renderer& renderer, const SurfaceBuffer& surfaces,
                              const std::vector<Light>& lights, RadianceEstimator& estimator,
                              const Progress& progress = {}, const std::vector<Luminaire>& luminaires = {});

// The goal where the goal has a value: pixels on goal triangles (first region that selects
// them), seen from their measured side. Region goals give the region's target, painted goals
// the interpolated vertex colour × paint_scale, ground-truth goals the irradiance of the known
// lights through `estimator` (required then; its sensors are replaced).
ILP_API LinearImage render_goal(const Renderer& renderer, const SurfaceBuffer& surfaces, const Goal& goal,
                        RadianceEstimator* estimator, const Progress& progress = {});

struct ToneMapOptions {
    float white = 0;              // irradiance shown at full brightness (0: 1.0)
    bool shade_by_albedo = false; // multiply by the surface albedo (a render) or not (a light meter)
    std::string unit;             // for the legend
    std::string title;            // caption line above the legend
    bool legend = true;           // a strip below the picture: grey ramp with ticks in `unit`
};
// The exposure a designer expects: the goal's `percentile` value (channel mean over sensors)
// lands at 70 % of full white. Falls back to 1 when every target is zero.
ILP_API float exposure_white(const SensorSet& sensors, float percentile = 0.9f);
// Pixels without a value are drawn in neutral grey shades so the geometry stays readable.
ILP_API Image tone_map(const Scene& scene, const SurfaceBuffer& surfaces, const LinearImage& image,
               const ToneMapOptions& options);

struct ErrorMapOptions {
    float scale = 0;      // |result − goal| shown at full colour (0: from the data, a "nice" number)
    std::string unit;
    std::string title;
    bool legend = true;   // colour bar with ticks in `unit`
};
// result − goal (channel mean) on goal pixels in a diverging map: blue too dark, white exactly
// right (error_zero_colour()), red too bright. Other surfaces in dark grey shades.
ILP_API Image error_map(const SurfaceBuffer& surfaces, const LinearImage& result, const LinearImage& goal,
                const ErrorMapOptions& options, float* used_scale = nullptr);
ILP_API Rgb error_colour(float t);          // t in [-1, 1] -> display sRGB in [0, 1]
ILP_API Rgb error_zero_colour();

// Where light can arrive: goal pixels (those `goal` has a value for, i.e. seen from their
// measured side) whose side faces the admissible space in green, those facing no admissible air
// (the floor inside a closed sofa, under a wall slab) in magenta, other surfaces grey.
ILP_API Image render_reachability(const Renderer& renderer, const SurfaceBuffer& surfaces, const LinearImage& goal,
                          const class AdmissibleSpace& space);

// Markers at the lights' projected positions: a filled disc (colour of the light) with a dark
// outline when visible, a hollow ring with a cross when occluded; numbered 1..N like the report.
// Markers outside the picture are skipped. Only the picture area (not the legend) is drawn on.
// A luminaire's aim is drawn as an arrow from its marker (1/25 of the scene's size long), or as a
// dark dot at the marker's centre when it points along the view (a downlight in the plan).
ILP_API void draw_light_markers(Image& image, const Renderer& renderer, const Camera& camera,
                        const std::vector<Light>& lights);

}  // namespace ilp
