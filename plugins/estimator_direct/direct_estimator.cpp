// The direct-light estimator: exact irradiance of unit-flux point lights, with visibility from
// Embree 3 shadow rays.
//
//   E = Φ · I(-ω) · max(0, n·ω) / d² · V(x, p),   Φ = 1, the same value in all three channels,
//
// where I is the light's intensity per unit flux toward the sensor: 1/(4π) for an isotropic
// light, its emission profile (ILP_CAP_EMISSION_PROFILES, ilp/plugin_emission.hpp) otherwise.
//
// Each (light, sensor) entry is computed independently of every other, so results do not depend
// on the thread count or on how the host tiles its blocks.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include <embree3/rtcore.h>

#include "embree_scene_builder.hpp"
#include "morton_order.hpp"
#include "ilp/plugin.hpp"
#include "ilp/plugin_emission.hpp"
#include "ilp/plugin_thread_pool.hpp"

namespace {

constexpr float kInvFourPi = 0.0795774715459476679f;  // 1 / (4π)
constexpr float kTNear = 1e-5f;         // well below any sensor offset (goal default 1e-3)
constexpr float kTFarScale = 1.0f - 1e-4f;  // stop short of the light, which may sit on a surface
constexpr size_t kRaysPerTask = 2048;     // small enough to balance, big enough to amortise
constexpr size_t kInlinePairs = 4096;   // refinement asks for ~one light: waking threads costs more

// Packets of rays from nearby sensors to one light traverse the same BVH nodes; measured on the
// demo apartment and Sponza (10,000 x 1,000, 2 threads), rtcOccluded8 over Morton-ordered
// sensors (ilp::common::morton_order) is 1.2-1.7x faster than rtcOccluded1 in the given order,
// with identical visibility.
std::vector<uint32_t> morton_order(const std::vector<ilp_sensor_desc>& sensors) {
    std::vector<float> xyz(3 * sensors.size());
    for (size_t i = 0; i < sensors.size(); ++i) std::copy_n(sensors[i].position, 3, &xyz[3 * i]);
    return ilp::common::morton_order(xyz.data(), sensors.size(), 3);
}

// Embree's ray packets of W lanes. Each lane's ray is traced on its own; the packet width only
// changes how many run side by side, so 8 and 16 lanes give the same visibility (checked by
// tests/unit/test_direct_estimator.cpp). 16 lanes where Embree runs them natively (AVX-512):
// 1.1-1.2x the throughput of 8 there (bench_direct).
template <size_t W>
struct Packet;
template <>
struct Packet<8> {
    using Ray = RTCRay8;
    static void occluded(const int* valid, RTCScene scene, RTCIntersectContext* ctx, Ray* ray) {
        rtcOccluded8(valid, scene, ctx, ray);
    }
};
template <>
struct Packet<16> {
    using Ray = RTCRay16;
    static void occluded(const int* valid, RTCScene scene, RTCIntersectContext* ctx, Ray* ray) {
        rtcOccluded16(valid, scene, ctx, ray);
    }
};

// Sensors in packet order, one array per coordinate (structure of arrays), padded with zero
// normals to a whole number of 16-ray packets: a packet's lanes are consecutive entries, so
// setting up its rays is a few vector operations instead of a gather per lane, and a padding
// lane faces no light (never traced).
struct LaneSensors {
    std::vector<float> px, py, pz, nx, ny, nz;
    std::vector<uint32_t> index;  // the sensor each entry is

    LaneSensors() = default;
    template <class Pick>
    LaneSensors(const std::vector<ilp_sensor_desc>& sensors, const std::vector<uint32_t>& order, Pick pick) {
        for (uint32_t i : order) {
            if (!pick(i)) continue;
            const ilp_sensor_desc& s = sensors[i];
            px.push_back(s.position[0]);
            py.push_back(s.position[1]);
            pz.push_back(s.position[2]);
            nx.push_back(s.normal[0]);
            ny.push_back(s.normal[1]);
            nz.push_back(s.normal[2]);
            index.push_back(i);
        }
        const size_t padded = (index.size() + 15) / 16 * 16;
        for (auto* v : {&px, &py, &pz, &nx, &ny, &nz}) v->resize(padded, 0.0f);
    }
};

unsigned default_threads() {
    unsigned n = std::thread::hardware_concurrency();
    return n ? n : 1;
}

class DirectEstimator final : public ilp::plugin::Estimator {
public:
    explicit DirectEstimator(ilp::plugin::Options& options)
        : threads_(static_cast<unsigned>(options.get_int("threads", default_threads(), 1, 1024))),
          pool_(threads_) {
        const long long native =
            rtcGetDeviceProperty(device_.handle(), RTC_DEVICE_PROPERTY_NATIVE_RAY16_SUPPORTED) ? 16 : 8;
        lanes_ = static_cast<size_t>(options.get_int("packet", native, 8, 16));
        if (lanes_ != 8 && lanes_ != 16)
            throw ilp::plugin::Failure(ILP_STATUS_INVALID_ARGUMENT,
                                       "option packet=" + std::to_string(lanes_) + ": expected 8 or 16");
    }

    static std::string describe() {
        return "Embree " RTC_VERSION_STRING " shadow rays (rtcOccluded8/16 packets over Morton-ordered sensors); "
               "options: threads=N (default " + std::to_string(default_threads()) +
               "), packet=8|16 (rays per packet; default 16 where Embree traces 16 natively, else 8)";
    }

    // The descriptors arrive checked by the SDK's adapter (ilp/plugin_descriptors.hpp).
    void set_scene(const ilp_scene_desc& desc) override {
        scene_.reset();
        scene_ = std::make_unique<ilp::embree::TriangleScene>(device_, desc);
    }

    void set_sensors(const ilp_sensor_desc* sensors, size_t count) override {
        sensors_.assign(sensors, sensors + count);
        all_ = LaneSensors(sensors_, morton_order(sensors_), [](uint32_t) { return true; });
    }

    void estimate(const ilp_estimate_args& args) override {
        if (lanes_ == 16) {
            trace<16>(args);
        } else {
            trace<8>(args);
        }
    }

    void set_profiles(const ilp_emission_profile* profiles, size_t count) override {
        profiles_.assign(profiles, count);
    }

private:
    template <size_t W>
    void trace(const ilp_estimate_args& args) {
        const ilp_light_emission* emission = ilp::plugin::emission_of(args);
        const size_t b = args.sensor_begin, ns = args.sensor_end - b;
        const size_t pairs = args.light_count * ns;
        if (pairs == 0) return;
        // The block's sensors in spatial order, so that the W rays of a packet run close together.
        const LaneSensors* in = &all_;
        LaneSensors sub;
        if (ns != sensors_.size()) {
            sub = LaneSensors(sensors_, all_.index, [&](uint32_t i) { return i >= b && i < args.sensor_end; });
            in = &sub;
        }
        const size_t per_light = (ns + W - 1) / W;  // packets per light
        constexpr size_t kPacketsPerTask = kRaysPerTask / W;
        const size_t packets = args.light_count * per_light;
        RTCScene scene = scene_->handle();
        auto task = [&](size_t t, unsigned) {
            const size_t q0 = t * kPacketsPerTask, q1 = std::min(packets, q0 + kPacketsPerTask);
            RTCIntersectContext ctx;
            rtcInitIntersectContext(&ctx);
            alignas(4 * W) typename Packet<W>::Ray ray;
            alignas(4 * W) int valid[W];
            alignas(4 * W) float value[W], n_dot_w[W], d2[W], d[W];
            for (size_t k = 0; k < W; ++k) {
                ray.time[k] = 0.0f;
                ray.mask[k] = 0xFFFFFFFFu;
                ray.id[k] = 0;
                ray.flags[k] = 0;
                ray.tnear[k] = kTNear;
            }
            for (size_t q = q0; q < q1; ++q) {
                const size_t l = q / per_light, first = (q - l * per_light) * W;
                const float lx = args.lights[3 * l], ly = args.lights[3 * l + 1], lz = args.lights[3 * l + 2];
                const ilp_light_emission* em =
                    emission && emission[l].profile != ILP_ISOTROPIC ? &emission[l] : nullptr;
                const size_t lanes = std::min<size_t>(W, ns - first);
                // Every lane computed, lit or not (no branch, so the loops vectorise); a lane is
                // traced only where the light is in front of the sensor, and is exactly 0 otherwise
                // (back side, light in the sensor's plane, padding). The same operations in the
                // same order as one lane at a time, so the same bits.
                const float *px = in->px.data() + first, *py = in->py.data() + first, *pz = in->pz.data() + first;
                const float *nx = in->nx.data() + first, *ny = in->ny.data() + first, *nz = in->nz.data() + first;
                for (size_t k = 0; k < W; ++k) {
                    const float wx = lx - px[k], wy = ly - py[k], wz = lz - pz[k];
                    n_dot_w[k] = nx[k] * wx + ny[k] * wy + nz[k] * wz;
                    d2[k] = wx * wx + wy * wy + wz * wz;
                    ray.org_x[k] = px[k];
                    ray.org_y[k] = py[k];
                    ray.org_z[k] = pz[k];
                    ray.dir_x[k] = wx;
                    ray.dir_y[k] = wy;
                    ray.dir_z[k] = wz;
                }
                for (size_t k = 0; k < W; ++k) d[k] = std::sqrt(d2[k]);
                // A luminaire's intensity is looked up after the shadow ray, for lit lanes only.
                const float intensity = em ? 1.0f : kInvFourPi;
                int any = 0;
                for (size_t k = 0; k < W; ++k) {
                    const bool lit = n_dot_w[k] > 0.0f;
                    const float e = intensity * n_dot_w[k] / (d2[k] * d[k]);
                    valid[k] = lit ? -1 : 0;
                    any |= valid[k];
                    value[k] = lit ? e : 0.0f;
                    ray.dir_x[k] /= d[k];
                    ray.dir_y[k] /= d[k];
                    ray.dir_z[k] /= d[k];
                    ray.tfar[k] = d[k] * kTFarScale;
                }
                if (any) Packet<W>::occluded(valid, scene, &ctx, &ray);
                for (size_t k = 0; k < lanes; ++k) {
                    // Embree marks an occluded ray by setting tfar to -inf.
                    float e = valid[k] && ray.tfar[k] >= 0.0f ? value[k] : 0.0f;
                    if (em && e > 0.0f) {
                        const float leaving[3] = {-ray.dir_x[k], -ray.dir_y[k], -ray.dir_z[k]};
                        e *= profiles_.toward(*em, leaving);
                    }
                    float* out = args.irradiance + 3 * (l * ns + (in->index[first + k] - b));
                    out[0] = out[1] = out[2] = e;
                    if (args.std_error) {  // exact up to float rounding: no Monte Carlo error
                        float* err = args.std_error + (out - args.irradiance);
                        err[0] = err[1] = err[2] = 0.0f;
                    }
                }
            }
        };
        // The host may cancel a long call (ilp_host_callbacks): the pool asks before every task.
        const ilp::plugin::Host host(args);
        const size_t tasks = (packets + kPacketsPerTask - 1) / kPacketsPerTask;
        if (pairs <= kInlinePairs) {
            ilp::plugin::ThreadPool::run_here(tasks, task, host);
        } else {
            pool_.run(tasks, task, host);
        }
    }

    unsigned threads_;
    ilp::plugin::EmissionProfiles profiles_;
    ilp::embree::Device device_{nullptr};  // Embree's default configuration
    std::unique_ptr<ilp::embree::TriangleScene> scene_;
    std::vector<ilp_sensor_desc> sensors_;
    LaneSensors all_;              // every sensor, in Morton order of their positions
    size_t lanes_ = 8;             // rays per packet: 8 or 16
    ilp::plugin::ThreadPool pool_;
};

}  // namespace

ILP_EXPORT_ESTIMATOR(DirectEstimator, "direct", "1.0.0",
                     "direct light with exact visibility (Embree shadow rays)", ILP_CAP_EMISSION_PROFILES)
