// The plugin SDK: header-only C++ on top of plugin_abi.h, so that a plugin author writes one
// class and one export line, never a function table. Nothing here needs libilp at link time.
//
//   class MyEstimator : public ilp::plugin::Estimator {
//   public:
//       explicit MyEstimator(ilp::plugin::Options& options);   // read options here
//       void set_scene(const ilp_scene_desc& scene) override;
//       void set_sensors(const ilp_sensor_desc* sensors, size_t count) override;
//       void estimate(const ilp_estimate_args& args) override;
//   };
//   ILP_EXPORT_ESTIMATOR(MyEstimator, "mine", "1.0.0", "what it does", 0)
//
// Luminaires: a plugin with ILP_CAP_EMISSION_PROFILES overrides set_profiles() (keep a copy, e.g.
// in an ilp::plugin::EmissionProfiles from ilp/plugin_emission.hpp) and reads per-light records
// in estimate() through ilp::plugin::emission_of(args).
//
// Every call is checked before it reaches the class (ilp/plugin_descriptors.hpp: finite numbers,
// index ranges, counts, struct_size, the sensor range, emission records), so a plugin does not
// validate its inputs by hand; each refusal names the field. ilp/plugin_thread_pool.hpp has a
// worker pool that rethrows a worker's exception and honours the host's cancellation.
//
// Exceptions thrown by the class are caught at the boundary and turned into a status + message.
// A plugin may also define `static std::string describe();` for extra listing lines.
#pragma once
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <map>
#include <new>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "ilp/plugin_abi.h"
#include "ilp/plugin_descriptors.hpp"
#include "ilp/plugin_failure.hpp"

namespace ilp::plugin {

// key=value options with typed access. Every key must be read once: finish() refuses leftovers,
// so a typo such as "bounce=2" is an error instead of a silent default.
class Options {
public:
    Options(const ilp_option* options, size_t count) {
        for (size_t i = 0; i < count; ++i) {
            if (!options[i].key || !options[i].value)
                throw Failure(ILP_STATUS_INVALID_ARGUMENT, "option with a NULL key or value");
            // A repeated key is refused: silently keeping one of two values hides a mistake.
            if (!values_.emplace(options[i].key, options[i].value).second)
                throw Failure(ILP_STATUS_INVALID_ARGUMENT,
                              std::string("option '") + options[i].key + "' given more than once");
        }
    }
    bool has(const std::string& key) const { return values_.count(key) != 0; }
    std::string get(const std::string& key, const std::string& fallback) {
        known_.insert(key);
        auto it = values_.find(key);
        return it == values_.end() ? fallback : it->second;
    }
    long long get_int(const std::string& key, long long fallback, long long lo, long long hi) {
        std::string text = get(key, "");
        if (text.empty()) return fallback;
        char* end = nullptr;
        long long v = std::strtoll(text.c_str(), &end, 10);
        if (*end != '\0' || v < lo || v > hi)
            throw Failure(ILP_STATUS_INVALID_ARGUMENT, "option " + key + "=" + text +
                                                           ": expected an integer in [" +
                                                           std::to_string(lo) + ", " +
                                                           std::to_string(hi) + "]");
        return v;
    }
    double get_double(const std::string& key, double fallback, double lo, double hi) {
        std::string text = get(key, "");
        if (text.empty()) return fallback;
        char* end = nullptr;
        double v = std::strtod(text.c_str(), &end);
        if (*end != '\0' || !(v >= lo && v <= hi))
            throw Failure(ILP_STATUS_INVALID_ARGUMENT, "option " + key + "=" + text +
                                                           ": expected a number in [" +
                                                           std::to_string(lo) + ", " +
                                                           std::to_string(hi) + "]");
        return v;
    }
    void finish() const {
        for (const auto& kv : values_) {
            if (known_.count(kv.first)) continue;
            std::string list;
            for (const auto& k : known_) list += (list.empty() ? "" : ", ") + k;
            throw Failure(ILP_STATUS_INVALID_ARGUMENT,
                          "unknown option '" + kv.first + "' (known: " +
                              (list.empty() ? std::string("none") : list) + ")");
        }
    }

private:
    std::map<std::string, std::string> values_;
    std::set<std::string> known_;
};

class Estimator {
public:
    virtual ~Estimator() = default;
    virtual void set_scene(const ilp_scene_desc& scene) = 0;
    virtual void set_sensors(const ilp_sensor_desc* sensors, size_t count) = 0;
    virtual void estimate(const ilp_estimate_args& args) = 0;
    // Luminaires (ILP_CAP_EMISSION_PROFILES): copy the profiles; the default refuses.
    virtual void set_profiles(const ilp_emission_profile* profiles, size_t count) {
        (void)profiles;
        (void)count;
        throw Failure(ILP_STATUS_UNSUPPORTED, "this estimator has no emission profiles (capability emission-profiles)");
    }
};

// The host's callbacks for one estimate() call (ilp_estimate_args.host), or none when the host
// is older or passed none: then cancelled() is always false and log() does nothing. Cheap to
// copy; usable from any thread while that call runs.
class Host {
public:
    Host() = default;
    explicit Host(const ilp_estimate_args& args) {
        if (args.struct_size >= offsetof(ilp_estimate_args, host) + sizeof args.host && args.host &&
            args.host->struct_size >= offsetof(ilp_host_callbacks, log) + sizeof args.host->log)
            callbacks_ = args.host;
    }
    bool cancelled() const {
        return callbacks_ && callbacks_->cancelled && callbacks_->cancelled(callbacks_->context) != 0;
    }
    // Throws the Failure that makes the call return ILP_STATUS_CANCELLED, when the host asks.
    void check_cancelled() const {
        if (cancelled()) throw Failure(ILP_STATUS_CANCELLED, "cancelled by the host");
    }
    void log(ilp_log_level level, const std::string& line) const {
        if (callbacks_ && callbacks_->log) callbacks_->log(callbacks_->context, level, line.c_str());
    }

private:
    const ilp_host_callbacks* callbacks_ = nullptr;
};

// The plugin ABI versions a plugin built with this SDK serves: today only ILP_PLUGIN_ABI_VERSION.
// A later SDK that bumps the version and still serves older hosts keeps their table layout and
// widens this range.
constexpr uint32_t kOldestServedAbi = 1;
constexpr bool serves_abi(uint32_t host_abi) {
    return host_abi >= kOldestServedAbi && host_abi <= ILP_PLUGIN_ABI_VERSION;
}

namespace detail {

inline void write_message(char* buf, size_t size, const char* text) {
    if (!buf || size == 0) return;
    std::snprintf(buf, size, "%s", text);
}

template <class F>
ilp_status guarded(char* message, size_t message_size, F&& f) noexcept {
    try {
        f();
        return ILP_STATUS_OK;
    } catch (const Failure& e) {
        write_message(message, message_size, e.what());
        return e.status();
    } catch (const std::bad_alloc&) {
        write_message(message, message_size, "out of memory");
        return ILP_STATUS_OUT_OF_MEMORY;
    } catch (const std::exception& e) {
        write_message(message, message_size, e.what());
        return ILP_STATUS_INTERNAL;
    } catch (...) {
        write_message(message, message_size, "unknown exception");
        return ILP_STATUS_INTERNAL;
    }
}

template <class T, class = void>
struct has_describe : std::false_type {};
template <class T>
struct has_describe<T, std::void_t<decltype(T::describe())>> : std::true_type {};

template <class T>
struct Adapter {
    static ilp_status describe(char* buf, size_t size) noexcept {
        return guarded(buf, size, [&] {
            if constexpr (has_describe<T>::value) {
                std::string text = T::describe();
                write_message(buf, size, text.c_str());
            } else {
                write_message(buf, size, "");
            }
        });
    }
    static ilp_status create(const ilp_option* options, size_t count, ilp_instance** out,
                             char* message, size_t message_size) noexcept {
        return guarded(message, message_size, [&] {
            if (!out) throw Failure(ILP_STATUS_INVALID_ARGUMENT, "create: NULL output pointer");
            *out = nullptr;
            Options opts(options, count);
            auto* e = new T(opts);
            Instance* i = nullptr;
            try {
                opts.finish();
                i = new Instance{e, BoundState{}};
            } catch (...) {
                delete e;
                throw;
            }
            *out = reinterpret_cast<ilp_instance*>(i);
        });
    }
    // What an ilp_instance points to: the plugin's object and what the adapter knows of the
    // calls so far (plugin_descriptors.hpp), so that each call is checked before it reaches it.
    struct Instance {
        Estimator* estimator;
        BoundState bound;
    };
    static Instance& self(ilp_instance* instance) {
        if (!instance) throw Failure(ILP_STATUS_INVALID_ARGUMENT, "NULL instance");
        return *reinterpret_cast<Instance*>(instance);
    }
    static void destroy(ilp_instance* instance) noexcept {
        if (!instance) return;
        auto* i = reinterpret_cast<Instance*>(instance);
        delete i->estimator;
        delete i;
    }
    // A call that fails leaves what it sets unset: an instance is never left believing in a
    // scene (sensors, profiles) that the plugin may have half-replaced.
    static ilp_status set_scene(ilp_instance* instance, const ilp_scene_desc* scene,
                                char* message, size_t message_size) noexcept {
        return guarded(message, message_size, [&] {
            Instance& i = self(instance);
            i.bound.scene = false;
            check_scene(scene);
            i.estimator->set_scene(*scene);
            i.bound.scene = true;
        });
    }
    static ilp_status set_sensors(ilp_instance* instance, const ilp_sensor_desc* sensors,
                                  size_t count, char* message, size_t message_size) noexcept {
        return guarded(message, message_size, [&] {
            Instance& i = self(instance);
            i.bound.sensors = 0;
            check_sensors(sensors, count);
            i.estimator->set_sensors(sensors, count);
            i.bound.sensors = count;
        });
    }
    static ilp_status estimate(ilp_instance* instance, const ilp_estimate_args* args,
                               char* message, size_t message_size) noexcept {
        return guarded(message, message_size, [&] {
            Instance& i = self(instance);
            check_estimate(args, i.bound);
            i.estimator->estimate(*args);
        });
    }
    static ilp_status set_profiles(ilp_instance* instance, const ilp_emission_profile* profiles,
                                   size_t count, char* message, size_t message_size) noexcept {
        return guarded(message, message_size, [&] {
            Instance& i = self(instance);
            i.bound.profiles = 0;
            check_profiles(profiles, count);
            i.estimator->set_profiles(profiles, count);
            i.bound.profiles = count;
        });
    }
};

}  // namespace detail
}  // namespace ilp::plugin

// One line at the end of a plugin's source file. CAPS is a combination of ILP_CAP_* bits.
// The entry serves the ABI versions of ilp::plugin::serves_abi() (this SDK's, ILP_PLUGIN_ABI_VERSION)
// and returns NULL to a host asking for any other, which the host reports as the plugin
// declining its version: ABI versions differ in layout (plugin_abi.h), so a table of one
// version handed to a host of another would be read wrongly. Within a version, fields appended
// later are struct_size-gated on both sides, so an older or newer build of the same version
// still gets the table.
#define ILP_EXPORT_ESTIMATOR(CLASS, NAME, VERSION, DESCRIPTION, CAPS)                           \
    extern "C" ILP_PLUGIN_EXPORT const ilp_plugin_table* ilp_plugin_entry(uint32_t host_abi) {   \
        using A = ::ilp::plugin::detail::Adapter<CLASS>;                                         \
        static const ilp_plugin_table table = {                                                  \
            sizeof(ilp_plugin_table), ILP_PLUGIN_ABI_VERSION, NAME, VERSION, DESCRIPTION, CAPS,  \
            &A::describe, &A::create, &A::destroy, &A::set_scene, &A::set_sensors, &A::estimate,  \
            &A::set_profiles};                                                                   \
        return ::ilp::plugin::serves_abi(host_abi) ? &table : nullptr;                           \
    }
