// The C-table adapter: a RadianceEstimator backed by a plugin's ilp_plugin_table.
//
// Thread-safety: like every RadianceEstimator, one instance is used from one thread at a time
// (the host serialises calls); plugins parallelise inside estimate(). Distinct instances may be
// used from different threads concurrently.
#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <limits>
#include <mutex>
#include <string>
#include <vector>

#include "estimator/plugin_call_tracker.hpp"
#include "estimator/plugin_exit_guard.hpp"
#include "estimator/plugin_module.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/progress.hpp"
#include "ilp/scene.hpp"

namespace ilp::estimator {

namespace {

const char* status_name(ilp_status s) {
    switch (s) {
        case ILP_STATUS_OK: return "ok";
        case ILP_STATUS_INVALID_ARGUMENT: return "invalid argument";
        case ILP_STATUS_UNSUPPORTED: return "unsupported";
        case ILP_STATUS_OUT_OF_MEMORY: return "out of memory";
        case ILP_STATUS_DEVICE_ERROR: return "device error";
        case ILP_STATUS_INTERNAL: return "internal error";
        case ILP_STATUS_CANCELLED: return "cancelled";
    }
    return "unknown status";
}

// Room for the plugin's message; always NUL-terminated before it is read, since a plugin may
// forget to terminate a truncated message.
struct MessageBuffer {
    char text[2048];
    MessageBuffer() { text[0] = '\0'; }
    std::string str(ilp_status status) {
        text[sizeof text - 1] = '\0';
        std::string s = text;
        if (s.empty()) s = std::string("failed with status '") + status_name(status) + "' (no message)";
        return s;
    }
};

class PluginEstimator final : public RadianceEstimator {
public:
    PluginEstimator(std::shared_ptr<const PluginModule> module, const EstimatorOptions& options)
        : module_(std::move(module)), table_(module_->table), info_(module_->info) {
        std::vector<ilp_option> opts;
        opts.reserve(options.size());
        for (const auto& kv : options) opts.push_back({kv.first.c_str(), kv.second.c_str()});
        MessageBuffer msg;
        ilp_instance* instance = nullptr;
        note_plugin_call("create()");
        const PluginExitGuard exit_guard_create(info_.path, "in create()");
        ilp_status st = table_->create(opts.data(), opts.size(), &instance, msg.text, sizeof msg.text);
        if (st != ILP_STATUS_OK) fail(msg.str(st));
        if (!instance) fail("create() reported success but returned no instance");
        instance_ = instance;
    }
    ~PluginEstimator() override {
        if (instance_) {
            note_plugin_call("destroy()");
            const PluginExitGuard exit_guard(info_.path, "in destroy()");
            table_->destroy(instance_);
        }
    }

    const EstimatorInfo& info() const override { return info_; }

    void set_scene(const Scene& scene) override {
        std::vector<float> positions;
        positions.reserve(scene.positions().size() * 3);
        for (const Vec3& p : scene.positions()) positions.insert(positions.end(), {p.x, p.y, p.z});
        std::vector<uint32_t> indices;
        std::vector<float> albedo;
        indices.reserve(scene.triangle_count() * 3);
        albedo.reserve(scene.triangle_count() * 3);
        for (size_t t = 0; t < scene.triangle_count(); ++t) {
            const Triangle& tri = scene.triangles()[t];
            indices.insert(indices.end(), {tri.v[0], tri.v[1], tri.v[2]});
            Rgb a = scene.albedo(t);
            albedo.insert(albedo.end(), {a.r, a.g, a.b});
        }
        ilp_scene_desc desc{};
        desc.struct_size = sizeof desc;
        desc.positions = positions.data();
        desc.vertex_count = scene.positions().size();
        desc.indices = indices.data();
        desc.triangle_count = scene.triangle_count();
        desc.albedo = albedo.data();
        const Vec3 up = scene.up();
        desc.up[0] = up.x;
        desc.up[1] = up.y;
        desc.up[2] = up.z;
        MessageBuffer msg;
        note_plugin_call("set_scene()");
        const PluginExitGuard exit_guard_set_scene(info_.path, "in set_scene()");
        ilp_status st = table_->set_scene(instance_, &desc, msg.text, sizeof msg.text);
        if (st != ILP_STATUS_OK) fail("set_scene: " + msg.str(st));
        has_scene_ = true;
    }

    void set_sensors(const std::vector<SensorPoint>& sensors) override {
        std::vector<ilp_sensor_desc> desc(sensors.size());
        for (size_t i = 0; i < sensors.size(); ++i) {
            const SensorPoint& s = sensors[i];
            desc[i] = {{s.position.x, s.position.y, s.position.z}, {s.normal.x, s.normal.y, s.normal.z}};
        }
        MessageBuffer msg;
        note_plugin_call("set_sensors()");
        const PluginExitGuard exit_guard_set_sensors(info_.path, "in set_sensors()");
        ilp_status st = table_->set_sensors(instance_, desc.data(), desc.size(), msg.text, sizeof msg.text);
        if (st != ILP_STATUS_OK) {
            sensor_count_ = 0;
            fail("set_sensors: " + msg.str(st));
        }
        sensor_count_ = sensors.size();
    }

    size_t sensor_count() const override { return sensor_count_; }

    void estimate(const Vec3* lights, size_t light_count, size_t sensor_begin, size_t sensor_end,
                  float* irradiance, float* std_error) override {
        run(lights, nullptr, light_count, sensor_begin, sensor_end, irradiance, std_error);
    }

    void set_profiles(const std::vector<EmissionProfile>& profiles) override {
        require_profiles();
        std::vector<ilp_emission_profile> desc(profiles.size());
        for (size_t i = 0; i < profiles.size(); ++i) {
            const EmissionProfile& p = profiles[i];
            p.validate(("estimator " + info_.name + ": emission profile " + std::to_string(i)).c_str());
            desc[i] = {p.gamma.data(), p.gamma.size(), p.c_planes.data(), p.c_planes.size(), p.intensity.data()};
        }
        MessageBuffer msg;
        note_plugin_call("set_profiles()");
        const PluginExitGuard exit_guard_set_profiles(info_.path, "in set_profiles()");
        profile_count_ = 0;
        ilp_status st = table_->set_profiles(instance_, desc.data(), desc.size(), msg.text, sizeof msg.text);
        if (st != ILP_STATUS_OK) fail("set_profiles: " + msg.str(st));
        profile_count_ = profiles.size();
    }

    void estimate_emission(const Vec3* lights, const LightEmission* emission, size_t light_count,
                           size_t sensor_begin, size_t sensor_end, float* irradiance, float* std_error) override {
        require_profiles();
        if (light_count && !emission) fail("estimate_emission(): NULL emission records");
        std::vector<ilp_light_emission> records(light_count);
        for (size_t l = 0; l < light_count; ++l) {
            const LightEmission& e = emission[l];
            if (e.profile != LightEmission::kIsotropic && e.profile >= profile_count_)
                fail("light " + std::to_string(l) + " names emission profile " + std::to_string(e.profile) +
                     " but " + std::to_string(profile_count_) + " were given to set_profiles()");
            const float nn = dot(e.nadir, e.nadir), cc = dot(e.c0, e.c0), nc = dot(e.nadir, e.c0);
            if (e.profile != LightEmission::kIsotropic &&
                !(std::fabs(nn - 1) < 1e-3f && std::fabs(cc - 1) < 1e-3f && std::fabs(nc) < 1e-3f))
                fail("light " + std::to_string(l) + ": nadir and c0 must be orthogonal unit vectors");
            records[l] = {e.profile, {e.nadir.x, e.nadir.y, e.nadir.z}, {e.c0.x, e.c0.y, e.c0.z}};
        }
        run(lights, records.data(), light_count, sensor_begin, sensor_end, irradiance, std_error);
    }

    void set_progress(const Progress* progress) override { progress_ = progress; }

private:
    // The host callbacks (plugin_abi.h) of an estimate() call: called from the plugin's threads,
    // so they read only the thread-safe CancelToken, and serialise the log; nothing may throw
    // back into the plugin.
    static int host_cancelled(void* context) noexcept {
        const Progress* p = static_cast<PluginEstimator*>(context)->progress_;
        return p && p->cancel && p->cancel->cancelled() ? 1 : 0;
    }
    static void host_log(void* context, ilp_log_level level, const char* message) noexcept {
        auto* self = static_cast<PluginEstimator*>(context);
        const Progress* p = self->progress_;
        if (!p || !p->log || !message) return;
        try {
            std::lock_guard<std::mutex> lock(self->log_mutex_);
            p->log("estimator " + self->info_.name + (level == ILP_LOG_WARNING ? " (warning): " : ": ") +
                   message);
        } catch (...) {
            // A failing log sink loses the line, never the estimate.
        }
    }

    // Refuses, saying so, a plugin that does not declare emission profiles or whose table
    // predates set_profiles.
    void require_profiles() const {
        const bool has_entry = table_->struct_size >= offsetof(ilp_plugin_table, set_profiles) + sizeof table_->set_profiles &&
                               table_->set_profiles != nullptr;
        if (!(info_.capabilities & ILP_CAP_EMISSION_PROFILES) || !has_entry)
            fail(std::string("has no emission profiles (capability emission-profiles") +
                 (info_.capabilities & ILP_CAP_EMISSION_PROFILES ? " declared, but its table has no set_profiles entry" : " not declared") +
                 "): it can only estimate isotropic lights; choose an estimator that supports luminaires (see: ilp estimators)");
    }

    void run(const Vec3* lights, const ilp_light_emission* emission, size_t light_count, size_t sensor_begin,
             size_t sensor_end, float* irradiance, float* std_error) {
        if (!has_scene_) fail("estimate() called before set_scene()");
        if (sensor_begin > sensor_end || sensor_end > sensor_count_)
            fail("sensor range [" + std::to_string(sensor_begin) + ", " + std::to_string(sensor_end) +
                 ") outside the " + std::to_string(sensor_count_) + " sensors given to set_sensors()");
        const size_t ns = sensor_end - sensor_begin;
        if (light_count == 0 || ns == 0) return;
        if (!lights || !irradiance) fail("estimate(): NULL light or output buffer");
        // Vec3 is three packed floats, which is exactly the ABI's light layout.
        static_assert(sizeof(Vec3) == 3 * sizeof(float), "Vec3 must be three packed floats");
        ilp_estimate_args args{};
        args.struct_size = sizeof args;
        args.lights = reinterpret_cast<const float*>(lights);
        args.light_count = light_count;
        args.sensor_begin = sensor_begin;
        args.sensor_end = sensor_end;
        args.irradiance = irradiance;
        args.std_error = std_error;
        args.emission = emission;
        ilp_host_callbacks host{};
        host.struct_size = sizeof host;
        host.context = this;
        host.cancelled = &PluginEstimator::host_cancelled;
        host.log = &PluginEstimator::host_log;
        args.host = progress_ ? &host : nullptr;
        // NaN-filled first: an entry the plugin forgets to write is then caught like a NaN it
        // writes, instead of passing stale memory to the solver.
        const size_t n = light_count * ns * 3;
        std::fill(irradiance, irradiance + n, std::numeric_limits<float>::quiet_NaN());
        if (std_error) std::fill(std_error, std_error + n, std::numeric_limits<float>::quiet_NaN());
        MessageBuffer msg;
        note_plugin_call("estimate()");
        const PluginExitGuard exit_guard_estimate(info_.path, "in estimate()");
        ilp_status st = table_->estimate(instance_, &args, msg.text, sizeof msg.text);
        // Cancelled is an answer only to a request; unasked, it is a failure like any other.
        if (st == ILP_STATUS_CANCELLED && host_cancelled(this)) throw Cancelled();
        if (st != ILP_STATUS_OK) fail(msg.str(st));
        check_output(irradiance, n, "irradiance", ns);
        if (std_error) check_output(std_error, n, "standard error", ns);
    }

    [[noreturn]] void fail(const std::string& message) const {
        throw Error("estimator " + info_.name + ": " + message);
    }

    // A plugin's bad number must not reach the solver, where it would surface far from its cause.
    void check_output(const float* v, size_t n, const char* what, size_t ns) const {
        // One branch-free pass (NaN fails both comparisons) before the entry-by-entry search for
        // the first bad one: the refinement checks one light's column per call.
        int bad = 0;
        for (size_t k = 0; k < n; ++k) bad |= int(!(v[k] >= 0.0f)) | int(!(v[k] <= FLT_MAX));
        if (!bad) return;
        for (size_t k = 0; k < n; ++k) {
            const float x = v[k];
            if (std::isfinite(x) && x >= 0.0f) continue;
            const size_t l = k / (3 * ns), s = (k / 3) % ns, c = k % 3;
            const char* kind = std::isnan(x) ? "NaN (or left an entry unwritten)" : (std::isinf(x) ? "an infinite value" : "a negative value");
            fail(std::string("returned ") + kind + " as " + what + " (light " + std::to_string(l) +
                 " of the block, sensor " + std::to_string(s) + " of the block, channel " +
                 std::to_string(c) + ")");
        }
    }

    std::shared_ptr<const PluginModule> module_;
    const ilp_plugin_table* table_;
    EstimatorInfo info_;
    ilp_instance* instance_ = nullptr;
    size_t sensor_count_ = 0;
    size_t profile_count_ = 0;  // profiles the plugin holds (last successful set_profiles)
    bool has_scene_ = false;
    const Progress* progress_ = nullptr;  // set_progress(): cancellation and log for estimate()
    std::mutex log_mutex_;
};

}  // namespace

std::unique_ptr<RadianceEstimator> make_plugin_estimator(std::shared_ptr<const PluginModule> module,
                                                         const EstimatorOptions& options) {
    return std::make_unique<PluginEstimator>(std::move(module), options);
}

}  // namespace ilp::estimator
