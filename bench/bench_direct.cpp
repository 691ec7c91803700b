// bench_direct: is estimator_direct as fast as Embree allows?
//
// For the demo apartment and each shared scene present: 10,000 random candidates inside the
// scene bounds x 1,000 floor-ish sensors (random points on upward-facing low triangles).
// Times (median of 3, interleaved) a raw rtcOccluded1 loop on 2 threads against
// estimator_direct (threads=2) through the plugin registry computing the full contribution
// matrix on the same inputs, and prints Mrays/s for both and their ratio. Both skip the rays of
// pairs where the light is behind the sensor, so both cast exactly the same rays.
//
// usage: bench_direct [scene.obj ...]     (default: demo/apartment.obj + ILP_SHARED_SCENES)
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <embree3/rtcore.h>

#include "bench_inputs.hpp"
#include "ilp/candidates.hpp"
#include "ilp/contribution.hpp"
#include "ilp/error.hpp"
#include "ilp/estimator.hpp"
#include "ilp/scene.hpp"

namespace fs = std::filesystem;
using ilp::Vec3;

namespace {

constexpr size_t kCandidates = 10000, kSensors = 1000;
constexpr int kThreads = 2, kRepeats = 3;

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

struct RawEmbree {
    RTCDevice device = rtcNewDevice(nullptr);
    RTCScene scene = nullptr;
    explicit RawEmbree(const ilp::Scene& s) {
        scene = rtcNewScene(device);
        RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
        auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                              12, s.positions().size()));
        auto* idx = static_cast<uint32_t*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                                   12, s.triangle_count()));
        for (size_t i = 0; i < s.positions().size(); ++i) {
            v[3 * i] = s.positions()[i].x;
            v[3 * i + 1] = s.positions()[i].y;
            v[3 * i + 2] = s.positions()[i].z;
        }
        for (size_t t = 0; t < s.triangle_count(); ++t)
            for (int k = 0; k < 3; ++k) idx[3 * t + k] = s.triangles()[t].v[k];
        rtcSetGeometryBuildQuality(g, RTC_BUILD_QUALITY_HIGH);
        rtcCommitGeometry(g);
        rtcAttachGeometry(scene, g);
        rtcReleaseGeometry(g);
        rtcSetSceneBuildQuality(scene, RTC_BUILD_QUALITY_HIGH);
        rtcCommitScene(scene);
    }
    ~RawEmbree() {
        rtcReleaseScene(scene);
        rtcReleaseDevice(device);
    }

    // Returns {rays cast, unoccluded rays}.
    std::pair<size_t, size_t> occlusion_loop(const std::vector<Vec3>& lights, const ilp::SensorSet& sensors) const {
        std::atomic<size_t> rays{0}, lit{0};
        auto work = [&](size_t l0, size_t l1) {
            RTCIntersectContext ctx;
            rtcInitIntersectContext(&ctx);
            size_t r = 0, v = 0;
            for (size_t l = l0; l < l1; ++l)
                for (const ilp::Sensor& s : sensors) {
                    const Vec3 w = lights[l] - s.position;
                    if (ilp::dot(w, s.normal) <= 0) continue;
                    const float d = ilp::length(w);
                    RTCRay ray;
                    ray.org_x = s.position.x, ray.org_y = s.position.y, ray.org_z = s.position.z;
                    ray.dir_x = w.x / d, ray.dir_y = w.y / d, ray.dir_z = w.z / d;
                    ray.tnear = 1e-5f;
                    ray.tfar = d * (1 - 1e-4f);
                    ray.time = 0, ray.mask = ~0u, ray.id = 0, ray.flags = 0;
                    rtcOccluded1(scene, &ctx, &ray);
                    ++r;
                    v += ray.tfar >= 0;
                }
            rays += r;
            lit += v;
        };
        std::vector<std::thread> pool;
        const size_t n = lights.size();
        for (int t = 0; t < kThreads; ++t) pool.emplace_back(work, n * t / kThreads, n * (t + 1) / kThreads);
        for (auto& t : pool) t.join();
        return {rays.load(), lit.load()};
    }
};

void bench_scene(const std::string& path, const ilp::PluginRegistry& registry) {
    const double t_load = now();
    const ilp::Scene scene = ilp::Scene::load(path);
    const double load_s = now() - t_load;
    std::mt19937_64 rng(20161);
    const ilp::Bounds b = scene.bounds();
    const std::vector<Vec3> lights = ilp::bench::lights_in_bounds(b, kCandidates, rng);
    ilp::SensorSet sensors;
    for (const ilp::SensorPoint& p : ilp::bench::low_floor_sensors(scene, kSensors, rng)) {
        ilp::Sensor s;
        s.position = p.position;
        s.normal = p.normal;
        sensors.push_back(s);
    }
    const ilp::CandidateSet candidates = ilp::CandidateSet::from_positions(lights, b);

    double t0 = now();
    RawEmbree raw(scene);
    const double raw_build = now() - t0;
    auto est = registry.create("direct", {{"threads", std::to_string(kThreads)}});
    t0 = now();
    est->set_scene(scene);
    const double plugin_build = now() - t0;

    std::vector<double> raw_s, plugin_s;
    std::pair<size_t, size_t> counts{0, 0};
    size_t plugin_nonzero = 0;
    for (int r = 0; r < kRepeats; ++r) {
        t0 = now();
        counts = raw.occlusion_loop(lights, sensors);
        raw_s.push_back(now() - t0);
        t0 = now();
        const ilp::ContributionMatrix m = ilp::compute_contributions(*est, candidates, sensors);
        plugin_s.push_back(now() - t0);
        plugin_nonzero = m.nonzeros() / 3;
    }
    const double raw_t = median(raw_s), plugin_t = median(plugin_s);
    const double rays = static_cast<double>(counts.first);
    std::printf("%-16s %8zu tris  load %5.2f s  BVH raw %.3f s / plugin %.3f s\n",
                fs::path(path).stem().string().c_str(), scene.triangle_count(), load_s, raw_build, plugin_build);
    std::printf("  %zu x %zu pairs, %.0f rays cast (light in front), %.1f %% unoccluded%s\n", kCandidates,
                kSensors, rays, 100.0 * double(counts.second) / std::max(1.0, rays),
                plugin_nonzero == counts.second ? "" : "  [MISMATCH raw vs plugin lit count]");
    std::printf("  raw rtcOccluded1 x%d: %7.3f s  %6.2f Mrays/s\n", kThreads, raw_t, rays / raw_t * 1e-6);
    std::printf("  estimator_direct:    %7.3f s  %6.2f Mrays/s   (full matrix via registry + compute_contributions)\n",
                plugin_t, rays / plugin_t * 1e-6);
    std::printf("  ratio plugin/raw throughput: %.2f\n\n", raw_t / plugin_t);
    std::fflush(stdout);
}

}  // namespace

int main(int argc, char** argv) {
    std::vector<std::string> scenes;
    for (int i = 1; i < argc; ++i) scenes.push_back(argv[i]);
    if (scenes.empty()) {
        const std::string demo = std::string(ILP_SOURCE_DIR) + "/demo/apartment.obj";
        if (fs::exists(demo))
            scenes.push_back(demo);
        else
            std::printf("demo scene %s not found: skipped\n", demo.c_str());
        const fs::path shared(ILP_SHARED_SCENES);
        if (!fs::is_directory(shared)) {
            std::printf("shared scenes folder %s absent: only the demo scene is measured\n", shared.string().c_str());
        } else {
            std::vector<std::string> found;
            for (const auto& dir : fs::directory_iterator(shared))
                if (dir.is_directory())
                    for (const auto& f : fs::directory_iterator(dir.path()))
                        if (f.path().extension() == ".obj") found.push_back(f.path().string());
            std::sort(found.begin(), found.end());
            scenes.insert(scenes.end(), found.begin(), found.end());
        }
    }
    std::printf("bench_direct: %zu candidates x %zu sensors, %d threads, median of %d, hardware threads %u\n\n",
                kCandidates, kSensors, kThreads, kRepeats, std::thread::hardware_concurrency());
    ilp::PluginRegistry registry;
    int failures = 0;
    for (const auto& s : scenes) {
        try {
            bench_scene(s, registry);
        } catch (const ilp::Error& e) {
            std::printf("%s: %s\n\n", s.c_str(), e.what());
            ++failures;
        }
    }
    return failures ? 1 : 0;
}
