// ColumnSource: the one place libilp binds an estimator to a sensor set (and to emission
// profiles). Which sensor set and which profiles an estimator holds is recorded per estimator
// in a small table, so a source re-binds only when another source of the same estimator was
// used since (set_sensors can be costly: the path tracer prepares per-sensor sampling there).
#include "ilp/column_source.hpp"

#include <atomic>
#include <mutex>
#include <string>
#include <unordered_map>
#include <utility>

#include "ilp/contribution.hpp"
#include "ilp/error.hpp"
#include "ilp/plugin_abi.h"

namespace ilp {

struct ColumnSource::Shared {
    std::vector<SensorPoint> points;
    uint64_t id = 0;
};

namespace {

std::atomic<uint64_t> g_next_binding_id{1};

uint64_t next_binding_id() { return g_next_binding_id.fetch_add(1, std::memory_order_relaxed); }

// What each estimator was last bound to by a source: sensor set and profile list ids.
struct Binding {
    uint64_t sensors = 0;
    uint64_t profiles = 0;
};

std::mutex g_bindings_mutex;
std::unordered_map<const RadianceEstimator*, Binding>& bindings() {
    static std::unordered_map<const RadianceEstimator*, Binding> table;
    return table;
}

}  // namespace

ColumnSource::ColumnSource(RadianceEstimator& estimator, const SensorSet& sensors)
    : ColumnSource(estimator, sensor_points(sensors)) {}

ColumnSource::ColumnSource(RadianceEstimator& estimator, std::vector<SensorPoint> sensors)
    : estimator_(&estimator) {
    auto shared = std::make_shared<Shared>();
    shared->points = std::move(sensors);
    shared->id = next_binding_id();
    sensors_ = std::move(shared);
}

ColumnSource::ColumnSource(RadianceEstimator* estimator, std::shared_ptr<const Shared> sensors,
                           std::shared_ptr<const std::vector<EmissionProfile>> profiles, uint64_t profiles_id)
    : estimator_(estimator), sensors_(std::move(sensors)), profiles_(std::move(profiles)), profiles_id_(profiles_id) {}

ColumnSource ColumnSource::at_sensors(std::vector<SensorPoint> sensors) const {
    auto shared = std::make_shared<Shared>();
    shared->points = std::move(sensors);
    shared->id = next_binding_id();
    ColumnSource s(estimator_, std::move(shared), profiles_, profiles_id_);
    s.fixed_emission_ = fixed_emission_;
    s.emission_ = emission_;
    return s;
}

ColumnSource ColumnSource::with_profiles(std::vector<EmissionProfile> profiles) const {
    return with_profiles(std::make_shared<const std::vector<EmissionProfile>>(std::move(profiles)));
}

ColumnSource ColumnSource::with_profiles(std::shared_ptr<const std::vector<EmissionProfile>> profiles) const {
    if (!profiles) throw Error("column source: with_profiles() was given no profile list");
    return ColumnSource(estimator_, sensors_, std::move(profiles), next_binding_id());
}

ColumnSource ColumnSource::with_emission(const LightEmission& emission) const {
    if (emission.profile != LightEmission::kIsotropic && (!profiles_ || emission.profile >= profiles_->size()))
        throw Error("column source: emission profile " + std::to_string(emission.profile) + " is not among the " +
                    std::to_string(profiles_ ? profiles_->size() : 0) + " profiles given to with_profiles()");
    ColumnSource s = *this;
    s.fixed_emission_ = emission.profile != LightEmission::kIsotropic;
    s.emission_ = emission;
    return s;
}

size_t ColumnSource::sensor_count() const { return sensors_->points.size(); }
const std::vector<SensorPoint>& ColumnSource::sensors() const { return sensors_->points; }
const EstimatorInfo& ColumnSource::estimator_info() const { return estimator_->info(); }
bool ColumnSource::global_illumination() const {
    return (estimator_->info().capabilities & ILP_CAP_GLOBAL_ILLUMINATION) != 0;
}
bool ColumnSource::has_profiles() const { return profiles_ != nullptr; }

void ColumnSource::require_sensors(const SensorSet& sensors, const char* what) const {
    const std::vector<SensorPoint>& mine = sensors_->points;
    bool same = mine.size() == sensors.size();
    for (size_t i = 0; same && i < mine.size(); ++i) {
        const Vec3 p = mine[i].position, q = sensors[i].position, n = mine[i].normal, m = sensors[i].normal;
        same = p.x == q.x && p.y == q.y && p.z == q.z && n.x == m.x && n.y == m.y && n.z == m.z;
    }
    if (!same)
        throw Error(std::string(what) + ": the column source holds another sensor set (" +
                    std::to_string(mine.size()) + " sensors) than the " + std::to_string(sensors.size()) +
                    " given; make the source from these sensors");
}

void ColumnSource::rebind() const {
    const std::lock_guard<std::mutex> lock(g_bindings_mutex);
    bindings().erase(estimator_);
}

void ColumnSource::bind() const {
    Binding wanted{sensors_->id, profiles_id_};
    Binding held;
    {
        const std::lock_guard<std::mutex> lock(g_bindings_mutex);
        auto it = bindings().find(estimator_);
        if (it != bindings().end()) held = it->second;
    }
    // An unprofiled source does not care which profiles the estimator holds.
    const bool sensors_ok = held.sensors == wanted.sensors && estimator_->sensor_count() == sensor_count();
    const bool profiles_ok = profiles_id_ == 0 || held.profiles == wanted.profiles;
    if (sensors_ok && profiles_ok) return;
    if (!sensors_ok) {
        {
            const std::lock_guard<std::mutex> lock(g_bindings_mutex);
            bindings().erase(estimator_);   // a failed set_sensors leaves nothing believed bound
        }
        estimator_->set_sensors(sensors_->points);
        if (estimator_->sensor_count() != sensor_count())
            throw Error("estimator '" + estimator_->info().name + "' reports " +
                        std::to_string(estimator_->sensor_count()) + " sensors after set_sensors(" +
                        std::to_string(sensor_count()) + ")");
        held.sensors = wanted.sensors;
    }
    if (!profiles_ok) {
        estimator_->set_profiles(*profiles_);
        held.profiles = wanted.profiles;
    }
    const std::lock_guard<std::mutex> lock(g_bindings_mutex);
    bindings()[estimator_] = held;
}

static void check_range(size_t begin, size_t end, size_t n) {
    if (begin > end || end > n)
        throw Error("column source: sensor range [" + std::to_string(begin) + ", " + std::to_string(end) +
                    ") outside the " + std::to_string(n) + " sensors of the set");
}

void ColumnSource::columns(const Vec3* positions, size_t count, float* out, float* std_error) const {
    columns(positions, count, 0, sensor_count(), out, std_error);
}

void ColumnSource::columns(const Vec3* positions, size_t count, size_t sensor_begin, size_t sensor_end, float* out,
                           float* std_error) const {
    check_range(sensor_begin, sensor_end, sensor_count());
    if (count == 0 || sensor_begin == sensor_end) return;
    bind();
    if (!fixed_emission_) {
        estimator_->estimate(positions, count, sensor_begin, sensor_end, out, std_error);
        return;
    }
    const std::vector<LightEmission> frames(count, emission_);
    estimator_->estimate_emission(positions, frames.data(), count, sensor_begin, sensor_end, out, std_error);
}

std::vector<float> ColumnSource::columns(const std::vector<Vec3>& positions) const {
    std::vector<float> out(positions.size() * 3 * sensor_count());
    columns(positions.data(), positions.size(), out.data());
    return out;
}

void ColumnSource::emission_columns(const Vec3* positions, const LightEmission* emission, size_t count,
                                    size_t sensor_begin, size_t sensor_end, float* out, float* std_error) const {
    check_range(sensor_begin, sensor_end, sensor_count());
    if (count == 0 || sensor_begin == sensor_end) return;
    bind();
    estimator_->estimate_emission(positions, emission, count, sensor_begin, sensor_end, out, std_error);
}

void ColumnSource::set_progress(const Progress* progress) const { estimator_->set_progress(progress); }

}  // namespace ilp
