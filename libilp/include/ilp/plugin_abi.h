/* The estimator plugin boundary: a versioned C ABI, so that plugins built by other compilers
 * (or other languages) can be loaded by any libilp of the same ABI major version.
 *
 * Rules (see docs/plugin-abi.md):
 *  - A plugin exports exactly one symbol, ilp_plugin_entry(). The host passes the ABI version
 *    it speaks; the plugin returns its table, or NULL when it cannot serve that version.
 *  - The structs passed one at a time (ilp_plugin_table, ilp_scene_desc, ilp_estimate_args)
 *    start with struct_size. New fields are only ever appended to them; a reader checks
 *    struct_size before touching an appended field, and a table need only be as large as its
 *    ABI version's first release (for ABI 1: through estimate). The array elements
 *    (ilp_option, ilp_sensor_desc) carry no struct_size: their stride is fixed, so growing
 *    them bumps ILP_PLUGIN_ABI_VERSION, as does removing or reordering any field, or changing
 *    the meaning of one.
 *  - No allocation, exception or C++ type crosses the boundary. The host owns all buffers.
 *    Every call returns an ilp_status and writes a NUL-terminated message into the host's
 *    buffer on failure.
 *  - Lights have unit flux (1 in the goal's flux unit); irradiance is returned per RGB
 *    channel. A light is isotropic unless the host gives it an emission profile (luminaires:
 *    ILP_CAP_EMISSION_PROFILES, set_profiles and ilp_estimate_args.emission below).
 */
#ifndef ILP_PLUGIN_ABI_H
#define ILP_PLUGIN_ABI_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define ILP_PLUGIN_ABI_VERSION 1u

#if defined(_WIN32)
#define ILP_PLUGIN_EXPORT __declspec(dllexport)
#else
#define ILP_PLUGIN_EXPORT __attribute__((visibility("default")))
#endif

typedef enum ilp_status {
    ILP_STATUS_OK = 0,
    ILP_STATUS_INVALID_ARGUMENT = 1, /* bad option, bad buffer, call out of order */
    ILP_STATUS_UNSUPPORTED = 2,      /* e.g. no OpenCL device matches the option */
    ILP_STATUS_OUT_OF_MEMORY = 3,
    ILP_STATUS_DEVICE_ERROR = 4,     /* a backend (Embree, OpenCL) reported a failure */
    ILP_STATUS_INTERNAL = 5,         /* anything else, including exceptions caught at the boundary */
    ILP_STATUS_CANCELLED = 6         /* the host's cancelled() callback asked the call to stop
                                      * (only ever returned when the host passed callbacks) */
} ilp_status;

/* Capability bits in ilp_plugin_table.capabilities. */
#define ILP_CAP_GLOBAL_ILLUMINATION (1ull << 0) /* contributions include indirect light */
#define ILP_CAP_STOCHASTIC (1ull << 1)          /* Monte Carlo: std_error is meaningful */
#define ILP_CAP_COLOURED (1ull << 2)            /* channels may differ (albedo is used) */
#define ILP_CAP_EMISSION_PROFILES (1ull << 3)   /* honours per-light emission profiles (luminaires) */

typedef struct ilp_option {
    const char* key;   /* e.g. "bounces" */
    const char* value; /* e.g. "2" */
} ilp_option;

typedef struct ilp_scene_desc {
    size_t struct_size;        /* sizeof(ilp_scene_desc) */
    const float* positions;    /* 3 floats per vertex */
    size_t vertex_count;
    const uint32_t* indices;   /* 3 per triangle */
    size_t triangle_count;
    const float* albedo;       /* 3 floats per triangle (linear RGB reflectance) */
    float up[3];               /* unit up vector of the scene */
} ilp_scene_desc;

typedef struct ilp_sensor_desc {
    float position[3];         /* already offset off the surface */
    float normal[3];           /* unit; the measured side */
} ilp_sensor_desc;

/* A luminaire's intensity distribution per unit flux, in the C-gamma system (ilp/emission.hpp):
 * gamma from the light's nadir (0) to 180 degrees, C the azimuth around the nadir from the
 * light's c0 (0) towards cross(c0, nadir) (90) up to 360. intensity[c * gamma_count + g] in W/sr
 * per W of flux (1 / (4 pi) everywhere for an isotropic light), bilinear between samples; the
 * C = 360 plane repeats C = 0. An array element (passed to set_profiles), so it cannot grow. */
typedef struct ilp_emission_profile {
    const float* gamma;        /* gamma_count angles, strictly ascending, first 0, last 180 */
    size_t gamma_count;        /* >= 2 */
    const float* c_planes;     /* c_count angles, strictly ascending, first 0, last 360 */
    size_t c_count;            /* >= 2 */
    const float* intensity;    /* gamma_count * c_count values, finite, >= 0 */
} ilp_emission_profile;

#define ILP_ISOTROPIC 0xffffffffu /* ilp_light_emission.profile of an isotropic light */

/* How one light emits: a profile given to set_profiles, and the light's frame. An array element
 * (ilp_estimate_args.emission), so it cannot grow. */
typedef struct ilp_light_emission {
    uint32_t profile;          /* index into the last set_profiles list, or ILP_ISOTROPIC */
    float nadir[3];            /* unit: the direction of gamma = 0 (the aim) */
    float c0[3];               /* unit, orthogonal to nadir: the direction of C = 0 */
} ilp_light_emission;

/* Severity of a line a plugin writes to the host's log (ilp_host_callbacks.log). */
typedef enum ilp_log_level {
    ILP_LOG_INFO = 0,
    ILP_LOG_WARNING = 1
} ilp_log_level;

/* What the host offers a plugin during one call (ilp_estimate_args.host). Any callback may be
 * NULL; context is the host's, passed back unchanged. Both callbacks may be called from any of
 * the plugin's threads, concurrently, and only while the call they were passed to runs. */
typedef struct ilp_host_callbacks {
    size_t struct_size;        /* sizeof(ilp_host_callbacks); fields are only ever appended */
    void* context;
    /* Non-zero when the host asks the call in progress to stop. Cheap: a long call polls it
     * (at least every ~100 ms of work) and then returns ILP_STATUS_CANCELLED; its outputs are
     * then discarded, so they need not be complete. */
    int (*cancelled)(void* context);
    /* One line (NUL-terminated, no newline needed) for the host's log. */
    void (*log)(void* context, ilp_log_level level, const char* message);
} ilp_host_callbacks;

typedef struct ilp_estimate_args {
    size_t struct_size;        /* sizeof(ilp_estimate_args) */
    const float* lights;       /* 3 floats per light position */
    size_t light_count;
    size_t sensor_begin;       /* half-open range into the sensors given to set_sensors */
    size_t sensor_end;
    /* irradiance[((l * (sensor_end - sensor_begin)) + s) * 3 + c], written completely */
    float* irradiance;
    /* same layout, standard error of each entry; NULL when the host does not want it */
    float* std_error;
    /* Appended (ABI 1, struct_size-gated): light_count records, or NULL when every light is
     * isotropic. The host sends non-NULL only to plugins with ILP_CAP_EMISSION_PROFILES, and
     * only indices below the count of its last set_profiles call. */
    const ilp_light_emission* emission;
    /* Appended (ABI 1, struct_size-gated): the host's callbacks for this call, or NULL. */
    const ilp_host_callbacks* host;
} ilp_estimate_args;

typedef struct ilp_instance ilp_instance; /* opaque, owned by the plugin */

typedef struct ilp_plugin_table {
    size_t struct_size;        /* sizeof(ilp_plugin_table) as the plugin was compiled */
    uint32_t abi_version;      /* ILP_PLUGIN_ABI_VERSION the plugin was compiled against */
    const char* name;          /* short, unique: "direct", "pathtrace", "opencl" */
    const char* version;       /* the plugin's own version, e.g. "1.0.0" */
    const char* description;   /* one line */
    uint64_t capabilities;     /* ILP_CAP_* bits */

    /* Extra lines for listings (e.g. OpenCL devices seen), '\n'-separated, written into buf.
     * May be NULL. Must not require an instance. */
    ilp_status (*describe)(char* buf, size_t buf_size);

    ilp_status (*create)(const ilp_option* options, size_t option_count, ilp_instance** out,
                         char* message, size_t message_size);
    void (*destroy)(ilp_instance* instance);
    ilp_status (*set_scene)(ilp_instance* instance, const ilp_scene_desc* scene, char* message,
                            size_t message_size);
    ilp_status (*set_sensors)(ilp_instance* instance, const ilp_sensor_desc* sensors,
                              size_t sensor_count, char* message, size_t message_size);
    ilp_status (*estimate)(ilp_instance* instance, const ilp_estimate_args* args, char* message,
                           size_t message_size);

    /* Appended (ABI 1, struct_size-gated); used only with ILP_CAP_EMISSION_PROFILES, may be NULL
     * otherwise. Replaces the instance's list of emission profiles with a copy of these (the
     * host's buffers live only for the call); later estimate calls index it. count may be 0. */
    ilp_status (*set_profiles)(ilp_instance* instance, const ilp_emission_profile* profiles,
                               size_t count, char* message, size_t message_size);
} ilp_plugin_table;

/* The one exported symbol. */
typedef const ilp_plugin_table* (*ilp_plugin_entry_fn)(uint32_t host_abi_version);
#define ILP_PLUGIN_ENTRY_SYMBOL "ilp_plugin_entry"

#ifdef __cplusplus
}
#endif

#endif /* ILP_PLUGIN_ABI_H */
