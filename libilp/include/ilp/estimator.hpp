// The RadianceEstimator interface the solver uses, and the registry that finds estimator
// plugins (shared libraries speaking plugin_abi.h). A host application may also implement
// RadianceEstimator in-process and hand it to the solver directly.
#pragma once
#include "ilp/export.hpp"
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "ilp/emission.hpp"
#include "ilp/math.hpp"

namespace ilp {

class Scene;
struct Progress;

struct SensorPoint {
    Vec3 position;
    Vec3 normal;
};

struct EstimatorInfo {
    std::string name;
    std::string version;
    std::string description;
    uint32_t abi_version = 0;
    uint64_t capabilities = 0;   // ILP_CAP_* bits
    std::string path;            // shared library it came from ("" for in-process)
    std::string details;         // extra listing lines (e.g. OpenCL devices), may be empty
};

using EstimatorOptions = std::vector<std::pair<std::string, std::string>>;

// Parses "key=value" (as given to --estimator-option). Throws ilp::Error on a missing '='.
ILP_API std::pair<std::string, std::string> parse_estimator_option(const std::string& text);

// Thread-safety: one instance is used from one thread at a time (the caller serialises calls);
// implementations parallelise inside estimate(). Distinct instances may run concurrently.
class ILP_API RadianceEstimator {
public:
    virtual ~RadianceEstimator() = default;
    virtual const EstimatorInfo& info() const = 0;

    virtual void set_scene(const Scene& scene) = 0;
    virtual void set_sensors(const std::vector<SensorPoint>& sensors) = 0;
    virtual size_t sensor_count() const = 0;

    // Irradiance of unit-flux isotropic point lights at sensors [sensor_begin, sensor_end):
    // irradiance[(l * (sensor_end - sensor_begin) + s) * 3 + c]. std_error (same layout) may be
    // null. Throws ilp::Error with the estimator's message on failure, or when the output holds
    // non-finite or negative values.
    virtual void estimate(const Vec3* lights, size_t light_count, size_t sensor_begin,
                          size_t sensor_end, float* irradiance, float* std_error) = 0;

    // Luminaires (estimators with ILP_CAP_EMISSION_PROFILES). set_profiles() gives the
    // distributions (emission.hpp) that later estimate_emission() calls index; it may be called
    // again (it replaces the list). estimate_emission() is estimate() with, per light, a profile
    // and orientation (emission[l]; LightEmission::kIsotropic for an isotropic light); the
    // output is still per unit flux, in the same layout. The defaults throw an ilp::Error saying
    // that this estimator has no emission profiles.
    virtual void set_profiles(const std::vector<EmissionProfile>& profiles);
    virtual void estimate_emission(const Vec3* lights, const LightEmission* emission,
                                   size_t light_count, size_t sensor_begin, size_t sensor_end,
                                   float* irradiance, float* std_error);

    // Cancellation and log for the estimate calls that follow, until the next set_progress
    // (nullptr: none); the caller keeps *progress alive meanwhile. A plugin estimator hands the
    // plugin progress->cancel and progress->log (ilp_host_callbacks), so that one long
    // estimate() call stops soon after a cancel request and throws ilp::Cancelled; the progress
    // callback itself is not called from there (plugins call back from their own threads). The
    // default ignores it: an in-process estimator is cancelled between calls only.
    virtual void set_progress(const Progress* progress);
};

// What discovery found: a usable plugin, or a file refused with its reason.
struct PluginRecord {
    std::string path;
    bool usable = false;
    std::string reason;          // why it was refused (empty when usable)
    EstimatorInfo info;          // filled when the entry table could be read
};

class ILP_API PluginRegistry {
public:
    // Search order: explicit paths (files or folders), then $ILP_PLUGIN_PATH (':'-separated),
    // then the plugin folder installed beside libilp. A later plugin with an already-seen name is
    // refused as a duplicate (the earlier one wins).
    explicit PluginRegistry(const std::vector<std::string>& explicit_paths = {},
                            bool use_environment = true, bool use_default_folder = true);
    ~PluginRegistry();
    PluginRegistry(const PluginRegistry&) = delete;
    PluginRegistry& operator=(const PluginRegistry&) = delete;

    const std::vector<PluginRecord>& records() const;
    const std::vector<std::string>& searched_folders() const;

    // Creates an estimator by plugin name. Throws ilp::Error when no usable plugin has that name
    // (listing the ones found and any refused ones), or when the plugin rejects the options.
    // The estimator keeps its plugin loaded, so it may outlive the registry.
    std::unique_ptr<RadianceEstimator> create(const std::string& name,
                                              const EstimatorOptions& options = {}) const;

    // The folder libilp looks in by default (beside the loaded libilp).
    static std::string default_plugin_folder();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace ilp
