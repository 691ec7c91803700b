// The plugin SDK's helpers (installed headers, compiled into plugins): the worker pool
// (ilp/plugin_thread_pool.hpp) runs every item once, rethrows the first exception and honours the
// host's cancellation; the adapter behind ILP_EXPORT_ESTIMATOR checks every descriptor before the
// plugin sees it (ilp/plugin_descriptors.hpp), naming the field it refuses; the exported entry
// serves the host's ABI version and declines any other; splitmix64 is the reference generator.
#include <doctest/doctest.h>

#include <dlfcn.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>
#include <system_error>
#include <thread>
#include <vector>

#include "ilp/plugin.hpp"
#include "ilp/plugin_emission.hpp"
#include "ilp/plugin_thread_pool.hpp"
#include "ilp/splitmix64.hpp"

namespace {

using ilp::plugin::Failure;
using ilp::plugin::Host;
using ilp::plugin::ThreadPool;

// A host whose cancelled() says yes once it has been asked `after` times.
struct CountingHost {
    std::atomic<int> asked{0};
    int after = 0;
    ilp_host_callbacks callbacks{};
    ilp_estimate_args args{};
    explicit CountingHost(int after_) : after(after_) {
        callbacks.struct_size = sizeof callbacks;
        callbacks.context = this;
        callbacks.cancelled = [](void* c) {
            auto* self = static_cast<CountingHost*>(c);
            return self->asked.fetch_add(1) >= self->after ? 1 : 0;
        };
        args.struct_size = sizeof args;
        args.host = &callbacks;
    }
};

// A plugin class that records what reaches it, behind the SDK's own adapter.
struct Recorder : ilp::plugin::Estimator {
    static int calls;
    explicit Recorder(ilp::plugin::Options&) {}
    void set_scene(const ilp_scene_desc&) override { ++calls; }
    void set_sensors(const ilp_sensor_desc*, size_t) override { ++calls; }
    void estimate(const ilp_estimate_args&) override { ++calls; }
    void set_profiles(const ilp_emission_profile*, size_t) override { ++calls; }
};
int Recorder::calls = 0;
using Adapter = ilp::plugin::detail::Adapter<Recorder>;

struct Refusal {
    ilp_status status;
    std::string message;
};

struct Instance {
    ilp_instance* handle = nullptr;
    char message[512] = {0};
    Instance() { REQUIRE(Adapter::create(nullptr, 0, &handle, message, sizeof message) == ILP_STATUS_OK); }
    ~Instance() { Adapter::destroy(handle); }
    template <class F>
    Refusal call(F&& f) {
        message[0] = '\0';
        const ilp_status st = f(handle, message, sizeof message);
        return {st, message};
    }
};

// A unit square (two triangles) in the plane y = 0, grey.
struct Square {
    std::vector<float> positions = {0, 0, 0, 1, 0, 0, 1, 0, 1, 0, 0, 1};
    std::vector<uint32_t> indices = {0, 1, 2, 0, 2, 3};
    std::vector<float> albedo = std::vector<float>(6, 0.5f);
    ilp_scene_desc desc() {
        ilp_scene_desc d{};
        d.struct_size = sizeof d;
        d.positions = positions.data();
        d.vertex_count = 4;
        d.indices = indices.data();
        d.triangle_count = 2;
        d.albedo = albedo.data();
        d.up[1] = 1;
        return d;
    }
};

Refusal set_scene(Instance& i, const ilp_scene_desc& d) {
    return i.call([&](ilp_instance* h, char* m, size_t n) { return Adapter::set_scene(h, &d, m, n); });
}
Refusal set_sensors(Instance& i, const std::vector<ilp_sensor_desc>& s) {
    return i.call([&](ilp_instance* h, char* m, size_t n) { return Adapter::set_sensors(h, s.data(), s.size(), m, n); });
}
Refusal estimate(Instance& i, const ilp_estimate_args& a) {
    return i.call([&](ilp_instance* h, char* m, size_t n) { return Adapter::estimate(h, &a, m, n); });
}

// A refusal of an invalid argument that the plugin class never saw, whose message has `text`.
void check_refused(const Refusal& r, int calls_before, const std::string& text) {
    INFO(r.message);
    CHECK(r.status == ILP_STATUS_INVALID_ARGUMENT);
    CHECK(r.message.find(text) != std::string::npos);
    CHECK(Recorder::calls == calls_before);
}

}  // namespace

TEST_CASE("plugin sdk: the pool runs every item exactly once, on every worker, whatever the count") {
    for (unsigned threads : {1u, 2u, 4u}) {
        ThreadPool pool(threads);
        CHECK(pool.size() == threads);
        for (size_t count : {size_t(0), size_t(1), size_t(7), size_t(1000)}) {
            std::vector<std::atomic<int>> seen(count);
            std::atomic<unsigned> bad_worker{0};
            pool.run(count, [&](size_t i, unsigned w) {
                seen[i].fetch_add(1);
                if (w >= threads) bad_worker = 1;
            });
            int wrong = 0;
            for (auto& s : seen) wrong += s.load() != 1;
            CHECK(wrong == 0);
            CHECK(bad_worker == 0u);
        }
    }
}

TEST_CASE("plugin sdk: the pool rethrows the first exception after its workers stop, and runs again") {
    ThreadPool pool(4);
    std::atomic<size_t> ran{0};
    std::atomic<bool> thrown{false};
    CHECK_THROWS_WITH_AS(pool.run(100000, [&](size_t i, unsigned) {
        ran.fetch_add(1);
        if (i == 50) {
            thrown.store(true);
            throw std::runtime_error("item 50 failed");
        }
        // Items after the throw take 1 ms each, so that the unwinding (slow under a sanitizer
        // and on a loaded machine) has time to reach the pool: a pool that did not stop would
        // run all 100,000 (about 33 s on the other three workers).
        if (thrown.load()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }), "item 50 failed", std::runtime_error);
    // The hand-out stopped at the failure: far fewer than all the items ran.
    CHECK(ran.load() < 100000u);
    // A Failure keeps its status through the pool.
    try {
        pool.run(10, [](size_t, unsigned) { throw Failure(ILP_STATUS_DEVICE_ERROR, "device lost"); });
        FAIL("no exception");
    } catch (const Failure& f) {
        CHECK(f.status() == ILP_STATUS_DEVICE_ERROR);
    }
    // The pool is usable after a failure.
    std::atomic<size_t> sum{0};
    pool.run(100, [&](size_t i, unsigned) { sum.fetch_add(i); });
    CHECK(sum.load() == 4950u);
}

TEST_CASE("plugin sdk: a pool whose threads cannot all start throws instead of terminating") {
    // In a child process whose address space leaves room for a few thread stacks only: the
    // constructor must stop and join the workers it started and rethrow std::system_error (a
    // joinable std::thread destroyed during the unwinding would call std::terminate: SIGABRT).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
    MESSAGE("skipped under a sanitizer (its shadow memory does not fit an address-space limit)");
    return;
#endif
    // scripts/test_split.sh runs this test against the Release build; a run with the ASan runtime
    // preloaded (scripts/sanitize.sh) could not map its shadow under the limit.
    if (ilp_test_paths::programs_sanitized()) {
        MESSAGE("skipped: the ASan runtime is preloaded (ILP_TEST_SANITIZED)");
        return;
    }
    const pid_t child = fork();
    REQUIRE(child >= 0);
    if (child == 0) {
        std::set_terminate([] { _exit(6); });  // std::terminate: a plain exit status, no handler
        long pages = 0;
        if (FILE* f = std::fopen("/proc/self/statm", "r")) {
            if (std::fscanf(f, "%ld", &pages) != 1) pages = 0;
            std::fclose(f);
        }
        if (pages <= 0) _exit(3);
        const rlim_t room = rlim_t(pages) * rlim_t(sysconf(_SC_PAGESIZE)) + (40u << 20);
        rlimit lim{room, room};
        if (setrlimit(RLIMIT_AS, &lim) != 0) _exit(4);
        try {
            ThreadPool pool(256);  // 255 stacks of 8 MiB: far beyond the 40 MiB left
            _exit(2);              // every thread started: the limit did not bite
        } catch (const std::system_error&) {
            _exit(0);
        } catch (...) {
            _exit(5);
        }
    }
    // Without the joins the unwinding either terminates or hangs (a condition variable with a
    // waiting worker is destroyed): the child gets 10 s.
    int status = 0;
    pid_t done = 0;
    for (int i = 0; i < 200 && done == 0; ++i) {
        done = waitpid(child, &status, WNOHANG);
        if (done == 0) usleep(50000);
    }
    if (done == 0) {
        kill(child, SIGKILL);
        waitpid(child, &status, 0);
        FAIL("the child hung in the pool's constructor");
    }
    REQUIRE(done == child);
    INFO("child status " << status);
    REQUIRE(WIFEXITED(status));  // not killed by std::terminate
    CHECK(WEXITSTATUS(status) == 0);
}

TEST_CASE("plugin sdk: the pool asks the host before every item and stops with ILP_STATUS_CANCELLED") {
    ThreadPool pool(3);
    for (bool here : {false, true}) {
        CountingHost host(20);
        std::atomic<size_t> ran{0};
        const Host h(host.args);
        auto body = [&](size_t, unsigned) { ran.fetch_add(1); };
        try {
            if (here)
                ThreadPool::run_here(1000, body, h);
            else
                pool.run(1000, body, h);
            FAIL("not cancelled");
        } catch (const Failure& f) {
            CHECK(f.status() == ILP_STATUS_CANCELLED);
        }
        // Each item ran only after a "no": 20 answers were "no", so at most 20 items ran.
        CHECK(ran.load() <= 20u);
        CHECK(ran.load() >= (here ? 20u : 1u));
    }
    // No host (or one that never says stop): every item runs.
    std::atomic<size_t> ran{0};
    pool.run(1000, [&](size_t, unsigned) { ran.fetch_add(1); }, Host());
    CHECK(ran.load() == 1000u);
}

TEST_CASE("plugin sdk: the adapter refuses bad scenes before the plugin sees them, naming the field") {
    Instance inst;
    Square sq;
    int calls = Recorder::calls;
    CHECK(set_scene(inst, sq.desc()).status == ILP_STATUS_OK);
    CHECK(Recorder::calls == ++calls);

    auto refused = [&](const ilp_scene_desc& d, const std::string& text) { check_refused(set_scene(inst, d), calls, text); };
    ilp_scene_desc d = sq.desc();
    d.struct_size = ilp::plugin::kSceneDescAbi1Size - 4;  // short of up
    refused(d, "scene.struct_size is " + std::to_string(ilp::plugin::kSceneDescAbi1Size - 4));
    // A record that ends with up (no tail padding, or an older host's ABI 1 size when a field
    // has been appended since) is whole: only the fields it covers are read.
    d = sq.desc();
    d.struct_size = offsetof(ilp_scene_desc, up) + sizeof d.up;
    CHECK(set_scene(inst, d).status == ILP_STATUS_OK);
    CHECK(Recorder::calls == ++calls);
    d = sq.desc();
    d.triangle_count = 0;
    refused(d, "the scene has no triangles");
    d = sq.desc();
    d.indices = nullptr;
    refused(d, "scene.indices is NULL for 2 triangles");
    sq.positions[4] = NAN;
    refused(sq.desc(), "set_scene: scene.positions[4] (vertex 1, coordinate y) is not finite");
    sq.positions[4] = 0;
    sq.indices[5] = 4;
    refused(sq.desc(), "set_scene: scene.indices[5]: triangle 1 refers to vertex 4 of 4 (scene.vertex_count)");
    sq.indices[5] = 3;
    sq.albedo[4] = 1.5f;
    refused(sq.desc(), "set_scene: scene.albedo[4] (triangle 1, channel 1) is 1.5, outside [0, 1]");
    sq.albedo[4] = 0.5f;
    d = sq.desc();
    d.up[1] = 0;
    refused(d, "set_scene: scene.up is not a finite unit vector (length 0)");
    // A NULL albedo is the plugin's to refuse (direct needs none).
    d = sq.desc();
    d.albedo = nullptr;
    CHECK(set_scene(inst, d).status == ILP_STATUS_OK);
}

TEST_CASE("plugin sdk: the adapter refuses bad sensors and bad estimate calls, naming the field") {
    Instance inst;
    Square sq;
    float lights[6] = {0.5f, 1, 0.5f, 0.2f, 2, 0.2f};
    float out[2 * 2 * 3];
    ilp_estimate_args a{};
    a.struct_size = sizeof a;
    a.lights = lights;
    a.light_count = 2;
    a.sensor_begin = 0;
    a.sensor_end = 2;
    a.irradiance = out;
    int calls = Recorder::calls;
    // Before any set_scene: refused.
    check_refused(estimate(inst, a), calls, "estimate: set_scene was not called");
    REQUIRE(set_scene(inst, sq.desc()).status == ILP_STATUS_OK);
    ++calls;

    std::vector<ilp_sensor_desc> s = {{{0.5f, 0.001f, 0.5f}, {0, 1, 0}}, {{0.2f, 0.001f, 0.7f}, {0, 1, 0}}};
    s[1].normal[1] = NAN;
    check_refused(set_sensors(inst, s), calls, "set_sensors: sensors[1].normal is not finite");
    s[1].normal[1] = 0.5f;
    CHECK_THROWS_WITH_AS(ilp::plugin::check_unit_normals(s.data(), s.size()),
                         "set_sensors: sensors[1].normal is not a unit vector (length 0.5)", Failure);
    s[1].normal[1] = 1;
    s[0].position[2] = INFINITY;
    check_refused(set_sensors(inst, s), calls, "set_sensors: sensors[0].position is not finite");
    s[0].position[2] = 0.5f;
    // A failed set_sensors leaves none set: the range past 0 sensors is refused.
    check_refused(estimate(inst, a), calls, "estimate: sensor range [0, 2) past the 0 sensors given to set_sensors");
    REQUIRE(set_sensors(inst, s).status == ILP_STATUS_OK);
    ++calls;
    CHECK(estimate(inst, a).status == ILP_STATUS_OK);
    CHECK(Recorder::calls == ++calls);

    a.sensor_end = 3;
    check_refused(estimate(inst, a), calls, "estimate: sensor range [0, 3) past the 2 sensors given to set_sensors");
    a.sensor_begin = 2;
    a.sensor_end = 1;
    check_refused(estimate(inst, a), calls, "estimate: sensor range [2, 1) ends before it begins");
    a.sensor_begin = 0;
    a.sensor_end = 2;
    lights[4] = NAN;
    check_refused(estimate(inst, a), calls, "estimate: light 1 is not finite (args.lights[4])");
    lights[4] = 2;
    a.irradiance = nullptr;
    check_refused(estimate(inst, a), calls, "estimate: args.irradiance is NULL");
    a.irradiance = out;
    a.struct_size = 8;
    check_refused(estimate(inst, a), calls, "estimate: args.struct_size is 8");
    a.struct_size = sizeof a;

    // Emission records: a profile index past those given to set_profiles, a skewed frame.
    ilp_light_emission em[2] = {{ILP_ISOTROPIC, {0, -1, 0}, {1, 0, 0}}, {0, {0, -1, 0}, {1, 0, 0}}};
    a.emission = em;
    check_refused(estimate(inst, a), calls, "light 1: emission profile 0 of 0 given to set_profiles");
    const float gamma[2] = {0, 180}, c[2] = {0, 360}, intensity[4] = {0.1f, 0.1f, 0.1f, 0.1f};
    ilp_emission_profile p{gamma, 2, c, 2, intensity};
    REQUIRE(inst.call([&](ilp_instance* h, char* m, size_t n) { return Adapter::set_profiles(h, &p, 1, m, n); }).status ==
            ILP_STATUS_OK);
    ++calls;
    CHECK(estimate(inst, a).status == ILP_STATUS_OK);
    CHECK(Recorder::calls == ++calls);
    em[1].c0[1] = 0.5f;
    check_refused(estimate(inst, a), calls, "light 1: nadir and c0 must be orthogonal unit vectors");
    // A bad profile is refused before the plugin copies it, and leaves no profiles set.
    const float bad_gamma[2] = {0, 90};
    ilp_emission_profile q{bad_gamma, 2, c, 2, intensity};
    check_refused(inst.call([&](ilp_instance* h, char* m, size_t n) { return Adapter::set_profiles(h, &q, 1, m, n); }),
                  calls, "emission profile 0 gamma angles must run from 0 to 180 degrees");
    em[1].c0[1] = 0;
    check_refused(estimate(inst, a), calls, "light 1: emission profile 0 of 0 given to set_profiles");
}

TEST_CASE("plugin sdk: ILP_EXPORT_ESTIMATOR serves the host's ABI version and declines any other") {
    const std::string path = std::string(ILP_TEST_PLUGIN_DIR) + "/sdk_abi.so";
    void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    REQUIRE_MESSAGE(handle != nullptr, dlerror());
    void* symbol = dlsym(handle, ILP_PLUGIN_ENTRY_SYMBOL);
    REQUIRE(symbol != nullptr);
    auto entry = reinterpret_cast<ilp_plugin_entry_fn>(symbol);
    const ilp_plugin_table* table = entry(ILP_PLUGIN_ABI_VERSION);
    REQUIRE(table != nullptr);
    CHECK(table->abi_version == ILP_PLUGIN_ABI_VERSION);
    CHECK(std::string(table->name) == "test_sdk_abi");
    CHECK(table->struct_size == sizeof(ilp_plugin_table));
    // An older host (there is no ABI 0) and a newer one get NULL, which the loader reports as
    // the plugin declining the version; the same table's layout would be misread by either.
    CHECK(entry(0) == nullptr);
    CHECK(entry(ILP_PLUGIN_ABI_VERSION + 1) == nullptr);
    CHECK(entry(UINT32_MAX) == nullptr);
    CHECK(entry(ILP_PLUGIN_ABI_VERSION) == table);
    CHECK(ilp::plugin::serves_abi(ILP_PLUGIN_ABI_VERSION));
    CHECK_FALSE(ilp::plugin::serves_abi(ILP_PLUGIN_ABI_VERSION + 1));
    dlclose(handle);
}

TEST_CASE("plugin sdk: splitmix64 is the reference SplitMix64 sequence") {
    // The reference generator seeded with 0 (state += 0x9E3779B97F4A7C15, then the mix): its
    // first outputs.
    uint64_t state = 0;
    const uint64_t expected[3] = {0xE220A8397B1DCDAFull, 0x6E789E6AA1B965F4ull, 0x06C45D188009454Full};
    for (uint64_t e : expected) {
        CHECK(ilp::splitmix64(state) == e);
        state += ilp::kSplitmix64Increment;
    }
}
