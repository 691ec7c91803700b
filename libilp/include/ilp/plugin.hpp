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

namespace ilp::plugin {

// Thrown by a plugin to report a specific status (anything else maps to ILP_STATUS_INTERNAL).
class Failure : public std::runtime_error {
public:
    Failure(ilp_status status, const std::string& message)
        : std::runtime_error(message), status_(status) {}
    ilp_status status() const noexcept { return status_; }

private:
    ilp_status status_;
};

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

// The part of ilp_estimate_args every ABI 1 host writes (through std_error); later fields are
// read only where struct_size covers them.
constexpr size_t kEstimateArgsAbi1Size = offsetof(ilp_estimate_args, std_error) + sizeof(float*);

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
            try {
                opts.finish();
            } catch (...) {
                delete e;
                throw;
            }
            *out = reinterpret_cast<ilp_instance*>(static_cast<Estimator*>(e));
        });
    }
    static Estimator* self(ilp_instance* instance) {
        if (!instance) throw Failure(ILP_STATUS_INVALID_ARGUMENT, "NULL instance");
        return reinterpret_cast<Estimator*>(instance);
    }
    static void destroy(ilp_instance* instance) noexcept {
        delete reinterpret_cast<Estimator*>(instance);
    }
    static ilp_status set_scene(ilp_instance* instance, const ilp_scene_desc* scene,
                                char* message, size_t message_size) noexcept {
        return guarded(message, message_size, [&] {
            if (!scene || scene->struct_size < sizeof(ilp_scene_desc))
                throw Failure(ILP_STATUS_INVALID_ARGUMENT, "set_scene: bad scene descriptor");
            self(instance)->set_scene(*scene);
        });
    }
    static ilp_status set_sensors(ilp_instance* instance, const ilp_sensor_desc* sensors,
                                  size_t count, char* message, size_t message_size) noexcept {
        return guarded(message, message_size, [&] {
            if (count && !sensors) throw Failure(ILP_STATUS_INVALID_ARGUMENT, "set_sensors: NULL");
            self(instance)->set_sensors(sensors, count);
        });
    }
    static ilp_status estimate(ilp_instance* instance, const ilp_estimate_args* args,
                               char* message, size_t message_size) noexcept {
        return guarded(message, message_size, [&] {
            if (!args || args->struct_size < kEstimateArgsAbi1Size)
                throw Failure(ILP_STATUS_INVALID_ARGUMENT, "estimate: bad argument struct");
            if (args->sensor_end < args->sensor_begin ||
                (args->light_count && !args->lights) || !args->irradiance)
                throw Failure(ILP_STATUS_INVALID_ARGUMENT, "estimate: bad buffers or range");
            self(instance)->estimate(*args);
        });
    }
    static ilp_status set_profiles(ilp_instance* instance, const ilp_emission_profile* profiles,
                                   size_t count, char* message, size_t message_size) noexcept {
        return guarded(message, message_size, [&] {
            if (count && !profiles) throw Failure(ILP_STATUS_INVALID_ARGUMENT, "set_profiles: NULL");
            self(instance)->set_profiles(profiles, count);
        });
    }
};

}  // namespace detail
}  // namespace ilp::plugin

// One line at the end of a plugin's source file. CAPS is a combination of ILP_CAP_* bits.
#define ILP_EXPORT_ESTIMATOR(CLASS, NAME, VERSION, DESCRIPTION, CAPS)                           \
    extern "C" ILP_PLUGIN_EXPORT const ilp_plugin_table* ilp_plugin_entry(uint32_t host_abi) {   \
        using A = ::ilp::plugin::detail::Adapter<CLASS>;                                         \
        static const ilp_plugin_table table = {                                                  \
            sizeof(ilp_plugin_table), ILP_PLUGIN_ABI_VERSION, NAME, VERSION, DESCRIPTION, CAPS,  \
            &A::describe, &A::create, &A::destroy, &A::set_scene, &A::set_sensors, &A::estimate,  \
            &A::set_profiles};                                                                   \
        (void)host_abi; /* the host compares table.abi_version and logs why it refuses */        \
        return &table;                                                                           \
    }
