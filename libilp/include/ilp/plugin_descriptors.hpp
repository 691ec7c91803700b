// The plugin SDK's checks of what a host passes through the ABI (plugin_abi.h): the scene, the
// sensors, the emission profiles and each estimate call's arguments. The adapter behind
// ILP_EXPORT_ESTIMATOR (ilp/plugin.hpp) runs them before it calls the plugin's class, so a
// plugin built with the SDK receives only descriptors that pass them:
//
//   set_scene     struct_size; vertex_count, triangle_count > 0 and below 2^32; positions and
//                 indices non-NULL; every coordinate finite; every index below vertex_count;
//                 albedo (when non-NULL) in [0, 1]; up a finite unit vector.
//   set_sensors   sensors non-NULL when count > 0; count below 2^32; positions and normals finite
//                 (check_unit_normals, for a plugin that needs unit normals, is its own call).
//   set_profiles  profiles non-NULL when count > 0; each profile's axes and intensities as
//                 plugin_abi.h describes them.
//   estimate      struct_size; a scene set; sensor_begin <= sensor_end <= the sensors given to
//                 set_sensors; lights and irradiance non-NULL; light positions finite; emission
//                 records (when the host sent them) naming a profile of the last set_profiles,
//                 with orthogonal unit nadir and c0.
//
// Each refusal is a Failure (ILP_STATUS_INVALID_ARGUMENT) whose message names the call, the
// field and the element: "set_scene: scene.positions[7] (vertex 2, coordinate z) is not finite".
// The functions are usable on their own (a plugin written against plugin_abi.h alone).
// Header-only, like the rest of the SDK.
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>

#include "ilp/plugin_abi.h"
#include "ilp/plugin_failure.hpp"

namespace ilp::plugin {

// The part of ilp_estimate_args every ABI 1 host writes (through std_error); later fields are
// read only where struct_size covers them.
constexpr size_t kEstimateArgsAbi1Size = offsetof(ilp_estimate_args, std_error) + sizeof(float*);
// The part of ilp_scene_desc every ABI 1 host writes (through up): a field appended within ABI 1
// makes sizeof larger, and a plugin built then must still take an older host's shorter record.
constexpr size_t kSceneDescAbi1Size = offsetof(ilp_scene_desc, up) + sizeof(float[3]);

namespace detail {

[[noreturn]] inline void refuse(const std::string& message) {
    throw Failure(ILP_STATUS_INVALID_ARGUMENT, message);
}
inline std::string number_text(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}
inline const char* axis_name(size_t k) { return k == 0 ? "x" : k == 1 ? "y" : "z"; }
inline float dot3(const float* a, const float* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline bool finite3(const float* v) { return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]); }
inline bool unit3(const float* v) { return finite3(v) && std::fabs(dot3(v, v) - 1.0f) <= 1e-3f; }
// Length of a vector for a message (NaN or infinite where a component is).
inline std::string length_text(const float* v) { return number_text(std::sqrt(double(dot3(v, v)))); }

// The axis-angle rules of one profile axis (gamma: 0 .. 180, C: 0 .. 360, strictly ascending).
inline void check_profile_axis(const float* a, size_t n, float last, const std::string& name) {
    if (a[0] != 0.0f || a[n - 1] != last)
        refuse(name + " angles must run from 0 to " + std::to_string(int(last)) + " degrees");
    for (size_t i = 1; i < n; ++i)
        if (!(a[i] > a[i - 1])) refuse(name + " angles must be strictly ascending");
}

}  // namespace detail

inline void check_scene(const ilp_scene_desc* scene) {
    using detail::refuse;
    if (!scene) refuse("set_scene: NULL scene descriptor");
    const ilp_scene_desc& s = *scene;
    if (s.struct_size < kSceneDescAbi1Size)
        refuse("set_scene: scene.struct_size is " + std::to_string(s.struct_size) + ", ABI 1 needs at least " +
               std::to_string(kSceneDescAbi1Size) + " bytes of ilp_scene_desc");
    if (s.vertex_count == 0 || s.triangle_count == 0)
        refuse("set_scene: the scene has no triangles (scene.vertex_count " + std::to_string(s.vertex_count) +
               ", scene.triangle_count " + std::to_string(s.triangle_count) + ")");
    constexpr size_t kMax = std::numeric_limits<uint32_t>::max();
    if (s.vertex_count > kMax) refuse("set_scene: scene.vertex_count " + std::to_string(s.vertex_count) + " is above 2^32 - 1");
    if (s.triangle_count > kMax)
        refuse("set_scene: scene.triangle_count " + std::to_string(s.triangle_count) + " is above 2^32 - 1");
    if (!s.positions) refuse("set_scene: scene.positions is NULL for " + std::to_string(s.vertex_count) + " vertices");
    if (!s.indices) refuse("set_scene: scene.indices is NULL for " + std::to_string(s.triangle_count) + " triangles");
    for (size_t i = 0; i < 3 * s.vertex_count; ++i)
        if (!std::isfinite(s.positions[i]))
            refuse("set_scene: scene.positions[" + std::to_string(i) + "] (vertex " + std::to_string(i / 3) +
                   ", coordinate " + detail::axis_name(i % 3) + ") is not finite");
    for (size_t i = 0; i < 3 * s.triangle_count; ++i)
        if (s.indices[i] >= s.vertex_count)
            refuse("set_scene: scene.indices[" + std::to_string(i) + "]: triangle " + std::to_string(i / 3) +
                   " refers to vertex " + std::to_string(s.indices[i]) + " of " + std::to_string(s.vertex_count) +
                   " (scene.vertex_count)");
    if (s.albedo)
        for (size_t i = 0; i < 3 * s.triangle_count; ++i)
            if (!(s.albedo[i] >= 0.0f && s.albedo[i] <= 1.0f))
                refuse("set_scene: scene.albedo[" + std::to_string(i) + "] (triangle " + std::to_string(i / 3) +
                       ", channel " + std::to_string(i % 3) + ") is " + detail::number_text(s.albedo[i]) +
                       ", outside [0, 1] (a reflectance above 1 would create energy)");
    if (!detail::unit3(s.up))
        refuse("set_scene: scene.up is not a finite unit vector (length " + detail::length_text(s.up) + ")");
}

inline void check_sensors(const ilp_sensor_desc* sensors, size_t count) {
    using detail::refuse;
    if (count && !sensors) refuse("set_sensors: sensors is NULL for " + std::to_string(count) + " sensors");
    if (count > std::numeric_limits<uint32_t>::max())
        refuse("set_sensors: " + std::to_string(count) + " sensors, more than 2^32 - 1");
    for (size_t i = 0; i < count; ++i) {
        if (!detail::finite3(sensors[i].position))
            refuse("set_sensors: sensors[" + std::to_string(i) + "].position is not finite");
        if (!detail::finite3(sensors[i].normal))
            refuse("set_sensors: sensors[" + std::to_string(i) + "].normal is not finite");
    }
}

// Not run by the adapter (a cosine-weighted estimator reads any finite normal as its direction
// and length): for a plugin that builds frames on the normals, as pathtrace does. Refuses a
// normal whose length is not 1 to within 1e-3.
inline void check_unit_normals(const ilp_sensor_desc* sensors, size_t count) {
    for (size_t i = 0; i < count; ++i)
        if (!detail::unit3(sensors[i].normal))
            detail::refuse("set_sensors: sensors[" + std::to_string(i) + "].normal is not a unit vector (length " +
                           detail::length_text(sensors[i].normal) + ")");
}

// One emission profile (ilp_emission_profile); `name` starts the message ("emission profile 3").
inline void check_profile(const ilp_emission_profile& p, const std::string& name) {
    using detail::refuse;
    if (p.gamma_count < 2 || p.c_count < 2 || !p.gamma || !p.c_planes || !p.intensity)
        refuse(name + ": needs at least 2 gamma and 2 C angles and non-NULL arrays");
    detail::check_profile_axis(p.gamma, p.gamma_count, 180.0f, name + " gamma");
    detail::check_profile_axis(p.c_planes, p.c_count, 360.0f, name + " C");
    if (p.c_count > std::numeric_limits<size_t>::max() / p.gamma_count)
        refuse(name + ": gamma_count x c_count overflows");
    for (size_t i = 0; i < p.gamma_count * p.c_count; ++i)
        if (!(std::isfinite(p.intensity[i]) && p.intensity[i] >= 0.0f))
            refuse(name + ": intensities must be finite and >= 0 (intensity[" + std::to_string(i) + "] is " +
                   detail::number_text(p.intensity[i]) + ")");
}

inline void check_profiles(const ilp_emission_profile* profiles, size_t count) {
    if (count && !profiles) detail::refuse("set_profiles: profiles is NULL for " + std::to_string(count) + " profiles");
    for (size_t i = 0; i < count; ++i) check_profile(profiles[i], "emission profile " + std::to_string(i));
}

// Light l's emission record against the `profile_count` profiles of the last set_profiles.
inline void check_emission(const ilp_light_emission& e, size_t l, size_t profile_count) {
    if (e.profile == ILP_ISOTROPIC) return;
    const std::string name = "light " + std::to_string(l);
    if (e.profile >= profile_count)
        detail::refuse(name + ": emission profile " + std::to_string(e.profile) + " of " + std::to_string(profile_count) +
                       " given to set_profiles");
    const float nn = detail::dot3(e.nadir, e.nadir), cc = detail::dot3(e.c0, e.c0), nc = detail::dot3(e.nadir, e.c0);
    if (!(std::fabs(nn - 1) < 1e-3f && std::fabs(cc - 1) < 1e-3f && std::fabs(nc) < 1e-3f))
        detail::refuse(name + ": nadir and c0 must be orthogonal unit vectors");
}

// What the adapter knows of an instance between calls: whether its last set_scene succeeded,
// and the counts of its last successful set_sensors and set_profiles.
struct BoundState {
    bool scene = false;
    size_t sensors = 0;
    size_t profiles = 0;
};

// The per-light emission records of an estimate call, or NULL when the host sent none (every
// light isotropic) or is older than the field.
inline const ilp_light_emission* emission_of(const ilp_estimate_args& args) {
    if (args.struct_size < offsetof(ilp_estimate_args, emission) + sizeof args.emission) return nullptr;
    return args.emission;
}

inline void check_estimate(const ilp_estimate_args* args, const BoundState& bound) {
    using detail::refuse;
    if (!args) refuse("estimate: NULL argument struct");
    const ilp_estimate_args& a = *args;
    if (a.struct_size < kEstimateArgsAbi1Size)
        refuse("estimate: args.struct_size is " + std::to_string(a.struct_size) + ", ABI 1 needs at least " +
               std::to_string(kEstimateArgsAbi1Size));
    if (!bound.scene) refuse("estimate: set_scene was not called (or its last call failed)");
    const std::string range = "[" + std::to_string(a.sensor_begin) + ", " + std::to_string(a.sensor_end) + ")";
    if (a.sensor_end < a.sensor_begin) refuse("estimate: sensor range " + range + " ends before it begins");
    if (a.sensor_end > bound.sensors)
        refuse("estimate: sensor range " + range + " past the " + std::to_string(bound.sensors) +
               " sensors given to set_sensors");
    if (a.light_count && !a.lights) refuse("estimate: args.lights is NULL for " + std::to_string(a.light_count) + " lights");
    if (!a.irradiance) refuse("estimate: args.irradiance is NULL");
    const size_t ns = a.sensor_end - a.sensor_begin;
    if (ns && a.light_count > std::numeric_limits<size_t>::max() / 3 / ns)
        refuse("estimate: " + std::to_string(a.light_count) + " lights x " + std::to_string(ns) +
               " sensors overflow the output's size");
    for (size_t i = 0; i < 3 * a.light_count; ++i)
        if (!std::isfinite(a.lights[i]))
            refuse("estimate: light " + std::to_string(i / 3) + " is not finite (args.lights[" + std::to_string(i) + "])");
    if (const ilp_light_emission* emission = emission_of(a))
        for (size_t l = 0; l < a.light_count; ++l) check_emission(emission[l], l, bound.profiles);
}

}  // namespace ilp::plugin
