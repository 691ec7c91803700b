// The direct-light estimator: exact irradiance of unit-flux isotropic point lights, with
// visibility from Embree 3 shadow rays.
//
//   E = Φ/(4π) · max(0, n·ω) / d² · V(x, p),   Φ = 1, the same value in all three channels.
//
// Each (light, sensor) entry is computed independently of every other, so results do not depend
// on the thread count or on how the host tiles its blocks.
#include <algorithm>
#include <atomic>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <embree3/rtcore.h>

#include "ilp/plugin.hpp"

namespace {

using ilp::plugin::Failure;

constexpr float kInvFourPi = 0.0795774715459476679f;  // 1 / (4π)
constexpr float kTNear = 1e-5f;         // well below any sensor offset (goal default 1e-3)
constexpr float kTFarScale = 1.0f - 1e-4f;  // stop short of the light, which may sit on a surface
constexpr size_t kPairsPerTask = 2048;  // small enough to balance, big enough to amortise
constexpr size_t kInlinePairs = 4096;   // refinement asks for ~one light: waking threads costs more

// A persistent pool: the solver's refinement calls estimate() thousands of times with small
// blocks, where starting threads per call would cost more than the rays.
class ThreadPool {
public:
    explicit ThreadPool(unsigned threads) {
        for (unsigned i = 1; i < threads; ++i) workers_.emplace_back([this] { work(); });
    }
    ~ThreadPool() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            stop_ = true;
        }
        wake_.notify_all();
        for (auto& t : workers_) t.join();
    }
    ThreadPool(const ThreadPool&) = delete;
    ThreadPool& operator=(const ThreadPool&) = delete;

    // Runs fn(0..tasks-1), each index exactly once, on the pool and the calling thread.
    void run(size_t tasks, const std::function<void(size_t)>& fn) {
        if (workers_.empty() || tasks <= 1) {
            for (size_t i = 0; i < tasks; ++i) fn(i);
            return;
        }
        {
            std::lock_guard<std::mutex> lock(mutex_);
            job_ = &fn;
            tasks_ = tasks;
            next_.store(0, std::memory_order_relaxed);
            busy_ = workers_.size();
            ++generation_;
        }
        wake_.notify_all();
        drain(fn, tasks);
        std::unique_lock<std::mutex> lock(mutex_);
        done_.wait(lock, [this] { return busy_ == 0; });
        job_ = nullptr;
    }

private:
    void drain(const std::function<void(size_t)>& fn, size_t tasks) {
        for (size_t i; (i = next_.fetch_add(1, std::memory_order_relaxed)) < tasks;) fn(i);
    }
    void work() {
        uint64_t seen = 0;
        for (;;) {
            const std::function<void(size_t)>* fn;
            size_t tasks;
            {
                std::unique_lock<std::mutex> lock(mutex_);
                wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
                if (stop_) return;
                seen = generation_;
                fn = job_;
                tasks = tasks_;
            }
            drain(*fn, tasks);
            std::lock_guard<std::mutex> lock(mutex_);
            if (--busy_ == 0) done_.notify_one();
        }
    }

    std::vector<std::thread> workers_;
    std::mutex mutex_;
    std::condition_variable wake_, done_;
    const std::function<void(size_t)>* job_ = nullptr;
    size_t tasks_ = 0;
    std::atomic<size_t> next_{0};
    size_t busy_ = 0;
    uint64_t generation_ = 0;
    bool stop_ = false;
};

void embree_error(void* user, RTCError code, const char* text) {
    auto* last = static_cast<std::string*>(user);
    *last = "Embree error " + std::to_string(static_cast<int>(code)) + ": " + (text ? text : "");
}

unsigned default_threads() {
    unsigned n = std::thread::hardware_concurrency();
    return n ? n : 1;
}

class DirectEstimator final : public ilp::plugin::Estimator {
public:
    explicit DirectEstimator(ilp::plugin::Options& options)
        : threads_(static_cast<unsigned>(options.get_int("threads", default_threads(), 1, 1024))) {
        device_ = rtcNewDevice(nullptr);
        if (!device_)
            throw Failure(ILP_STATUS_DEVICE_ERROR,
                          "rtcNewDevice failed (Embree error " +
                              std::to_string(static_cast<int>(rtcGetDeviceError(nullptr))) + ")");
        rtcSetDeviceErrorFunction(device_, &embree_error, &embree_message_);
        pool_ = std::make_unique<ThreadPool>(threads_);
    }
    ~DirectEstimator() override {
        pool_.reset();
        if (scene_) rtcReleaseScene(scene_);
        if (device_) rtcReleaseDevice(device_);
    }

    static std::string describe() {
        return "Embree " RTC_VERSION_STRING " shadow rays (rtcOccluded1); options: threads=N (default " +
               std::to_string(default_threads()) + ")";
    }

    void set_scene(const ilp_scene_desc& desc) override {
        if (desc.vertex_count == 0 || desc.triangle_count == 0 || !desc.positions || !desc.indices)
            throw Failure(ILP_STATUS_INVALID_ARGUMENT, "set_scene: the scene has no triangles");
        for (size_t i = 0; i < desc.triangle_count * 3; ++i)
            if (desc.indices[i] >= desc.vertex_count)
                throw Failure(ILP_STATUS_INVALID_ARGUMENT,
                              "set_scene: triangle " + std::to_string(i / 3) + " refers to vertex " +
                                  std::to_string(desc.indices[i]) + " of " +
                                  std::to_string(desc.vertex_count));
        if (scene_) {
            rtcReleaseScene(scene_);
            scene_ = nullptr;
        }
        embree_message_.clear();
        RTCScene scene = rtcNewScene(device_);
        RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
        // Embree-allocated buffers carry the padding its SIMD loads need past the last vertex.
        auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
            geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), desc.vertex_count));
        auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(
            geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), desc.triangle_count));
        if (!v || !idx) {
            rtcReleaseGeometry(geom);
            rtcReleaseScene(scene);
            throw Failure(ILP_STATUS_OUT_OF_MEMORY, "set_scene: " + embree_message_);
        }
        std::copy(desc.positions, desc.positions + 3 * desc.vertex_count, v);
        std::copy(desc.indices, desc.indices + 3 * desc.triangle_count, idx);
        rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
        rtcCommitGeometry(geom);
        rtcAttachGeometry(scene, geom);
        rtcReleaseGeometry(geom);
        rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
        rtcCommitScene(scene);
        if (rtcGetDeviceError(device_) != RTC_ERROR_NONE || !embree_message_.empty()) {
            rtcReleaseScene(scene);
            throw Failure(ILP_STATUS_DEVICE_ERROR, "set_scene: " + embree_message_);
        }
        scene_ = scene;
    }

    void set_sensors(const ilp_sensor_desc* sensors, size_t count) override {
        for (size_t i = 0; i < count; ++i)
            for (int k = 0; k < 3; ++k)
                if (!std::isfinite(sensors[i].position[k]) || !std::isfinite(sensors[i].normal[k]))
                    throw Failure(ILP_STATUS_INVALID_ARGUMENT,
                                  "set_sensors: sensor " + std::to_string(i) + " is not finite");
        sensors_.assign(sensors, sensors + count);
    }

    void estimate(const ilp_estimate_args& args) override {
        if (!scene_) throw Failure(ILP_STATUS_INVALID_ARGUMENT, "estimate: set_scene was not called");
        if (args.sensor_end > sensors_.size())
            throw Failure(ILP_STATUS_INVALID_ARGUMENT,
                          "estimate: sensor range ends at " + std::to_string(args.sensor_end) +
                              " but only " + std::to_string(sensors_.size()) + " sensors are set");
        for (size_t i = 0; i < 3 * args.light_count; ++i)
            if (!std::isfinite(args.lights[i]))
                throw Failure(ILP_STATUS_INVALID_ARGUMENT,
                              "estimate: light " + std::to_string(i / 3) + " is not finite");
        const size_t ns = args.sensor_end - args.sensor_begin;
        const size_t pairs = args.light_count * ns;
        if (pairs == 0) return;
        const ilp_sensor_desc* sensors = sensors_.data() + args.sensor_begin;
        RTCScene scene = scene_;
        auto task = [&](size_t t) {
            const size_t k0 = t * kPairsPerTask, k1 = std::min(pairs, k0 + kPairsPerTask);
            RTCIntersectContext ctx;
            rtcInitIntersectContext(&ctx);
            for (size_t k = k0; k < k1; ++k) {
                const size_t l = k / ns, s = k - l * ns;
                const float* p = args.lights + 3 * l;
                const ilp_sensor_desc& x = sensors[s];
                const float wx = p[0] - x.position[0], wy = p[1] - x.position[1],
                            wz = p[2] - x.position[2];
                const float n_dot_w = x.normal[0] * wx + x.normal[1] * wy + x.normal[2] * wz;
                float e = 0.0f;
                if (n_dot_w > 0.0f) {  // back side (or light in the sensor's plane) is exactly 0
                    const float d2 = wx * wx + wy * wy + wz * wz;
                    const float d = std::sqrt(d2);
                    RTCRay ray;
                    ray.org_x = x.position[0];
                    ray.org_y = x.position[1];
                    ray.org_z = x.position[2];
                    ray.dir_x = wx / d;
                    ray.dir_y = wy / d;
                    ray.dir_z = wz / d;
                    ray.tnear = kTNear;
                    ray.tfar = d * kTFarScale;
                    ray.time = 0.0f;
                    ray.mask = 0xFFFFFFFFu;
                    ray.id = 0;
                    ray.flags = 0;
                    rtcOccluded1(scene, &ctx, &ray);
                    // Embree marks an occluded ray by setting tfar to -inf.
                    if (ray.tfar >= 0.0f) e = kInvFourPi * n_dot_w / (d2 * d);
                }
                float* out = args.irradiance + 3 * k;
                out[0] = out[1] = out[2] = e;
            }
            if (args.std_error)  // exact up to float rounding: no Monte Carlo error
                std::fill(args.std_error + 3 * k0, args.std_error + 3 * k1, 0.0f);
        };
        const size_t tasks = (pairs + kPairsPerTask - 1) / kPairsPerTask;
        if (pairs <= kInlinePairs) {
            for (size_t t = 0; t < tasks; ++t) task(t);
        } else {
            pool_->run(tasks, task);
        }
    }

private:
    unsigned threads_;
    RTCDevice device_ = nullptr;
    RTCScene scene_ = nullptr;
    std::string embree_message_;
    std::vector<ilp_sensor_desc> sensors_;
    std::unique_ptr<ThreadPool> pool_;
};

}  // namespace

ILP_EXPORT_ESTIMATOR(DirectEstimator, "direct", "1.0.0",
                     "direct light with exact visibility (Embree shadow rays)", 0)
