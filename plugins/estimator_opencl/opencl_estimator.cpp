// The OpenCL estimator: the same direct-light contribution as estimator_direct,
//
//   E = Φ · I(-ω) · max(0, n·ω) / d² · V(x, p),   Φ = 1, the same value in all three channels,
//
// with I = 1/(4π), or the light's emission profile (ILP_CAP_EMISSION_PROFILES): the tables live
// in two device buffers (set_profiles), the per-light frames in a third (estimate).
//
// computed by OpenCL 1.2 kernels (kernels/*.cl, embedded at build time) over a binned-SAH BVH
// built on the host and collapsed to 8-wide nodes over packets of four triangles
// (bvh_builder.hpp). The scene is uploaded once per set_scene, sensors once per set_sensors
// (with their Morton order: neighbouring work-items trace rays from neighbouring sensors, which
// visit the same nodes, so the tree's working set stays in cache); estimate() uploads only the
// block's light positions (in Morton order too), sets only the arguments that change, and waits
// once per launch, on the read-back of its output (a blocking read when small, a map when
// large): one value per pair in the launch's order, which the host copies into the block's rows
// and columns (read_output). A work-item traces a tile of
// 8 sensors x 8 lights (kernels/contribution.cl), its eight rays toward a light either one at a
// time, each trying the occluders its tile's earlier rays found before a traversal
// (kernels/bvh_occlusion.cl), or together as one packet (kernels/bvh_packet.cl; traversal=).
// A cached occluder counts only where its leaf box passes the same slab test the traversal
// applies, and each lane of a packet makes the decisions its ray alone makes, so each entry is
// the one an independent traversal gives: results do not depend on the traversal, the block
// tiling, the sensor order or the work-group size.
//
// Options:
//   platform=<index | name or vendor substring>   default: every platform
//   device=<index within its platform | name substring>
//   type=cpu|gpu|accelerator|all                  default all (a GPU is preferred when several match)
//   work_group=N                                  work-items per group along the sensors; 0 = auto (a
//                                                 multiple of the kernel's preferred multiple near 8)
//   traversal=auto|packet|ray                     packet: a tile's eight rays toward a light traverse the
//                                                 BVH together (kernels/bvh_packet.cl); ray: one at a
//                                                 time (kernels/bvh_occlusion.cl); auto (default): on
//                                                 CPU devices packet for scenes up to
//                                                 kPacketMaxTriangles, ray above; ray elsewhere. The
//                                                 same entries either way.
//   threads=N                                     accepted for uniformity with `direct`, ignored: the
//                                                 OpenCL runtime schedules (PoCL: POCL_MAX_PTHREAD_COUNT)
//   inject_build_error=1                          TESTING AID: appends a syntax error to the kernel
//                                                 source so the build-failure path can be exercised
#include <CL/cl.h>

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "bvh_builder.hpp"
#include "cl_device.hpp"
#include "cl_handles.hpp"
#include "cl_program.hpp"
#include "ilp/plugin.hpp"
#include "ilp/plugin_emission.hpp"
#include "morton_order.hpp"

namespace {

using ilp::plugin::Failure;
using namespace ilp::opencl;

constexpr float kTNear = 1e-5f;  // as estimator_direct: well below any sensor offset
// Output of one kernel launch. Bounds device memory, and on GPUs keeps each launch far below
// display-watchdog limits; the block is computed in as many launches as needed.
constexpr size_t kMaxPairsPerLaunch = size_t(1) << 22;
// Outputs up to this size are read back rather than mapped (read_output).
constexpr size_t kReadBackBytes = size_t(1) << 18;
// Sensors and lights per work-item (ILP_SENSORS_PER_ITEM, ILP_LIGHTS_PER_ITEM in
// kernels/contribution.cl): 8 x 8 measured 2-3 % faster than 16 x 4 and 16 x 2, within noise of
// 4 x 16, 8 x 16 and 16 x 8.
constexpr size_t kSensorsPerItem = 8;
constexpr size_t kLightsPerItem = 8;
// traversal=auto on a CPU device: packets up to this many triangles. Measured with bench_opencl
// on PoCL (bench/RESULTS.md), opencl's throughput with packets against single rays, alternating
// runs: 1.11x on a 36-triangle box (ten pairs; mostly unoccluded rays, where the single rays'
// occluder caches cost without paying), 0.86x on the 2.3k-triangle demo flat (five pairs;
// occluded rays, where the caches pay), 0.89x at 4.5k (ten pairs), 0.4-0.6x at 66k-270k (one
// run each, before the helpers were inlined: a tile's rays spread over many small deep nodes).
// The crossover lies between 36 and 2,316 triangles; 1,024 is not measured.
constexpr size_t kPacketMaxTriangles = 1024;

class OpenclEstimator final : public ilp::plugin::Estimator {
public:
    explicit OpenclEstimator(ilp::plugin::Options& options) {
        DeviceSelection sel;
        sel.platform = options.get("platform", "");
        sel.device = options.get("device", "");
        sel.type = options.get("type", "all");
        work_group_ = size_t(options.get_int("work_group", 0, 0, 1 << 16));
        const std::string traversal = options.get("traversal", "auto");
        if (traversal != "auto" && traversal != "packet" && traversal != "ray")
            throw Failure(ILP_STATUS_INVALID_ARGUMENT,
                          "option traversal=" + traversal + ": expected auto, packet or ray");
        (void)options.get_int("threads", 0, 0, 1 << 16);
        // Read only when given, so that the testing aid stays out of the "known options" list.
        bool inject_error =
            options.has("inject_build_error") && options.get_int("inject_build_error", 0, 0, 1) != 0;
        options.finish();  // refuse typos before paying for a kernel build

        device_ = select_device(sel);
        cl_int err = CL_SUCCESS;
        cl_context_properties props[] = {CL_CONTEXT_PLATFORM,
                                         reinterpret_cast<cl_context_properties>(device_.platform), 0};
        context_.reset(clCreateContext(props, 1, &device_.device, nullptr, nullptr, &err));
        check(err, "clCreateContext");
        queue_.reset(clCreateCommandQueue(context_.get(), device_.device, 0, &err));
        check(err, "clCreateCommandQueue");

        std::string source = kernel_defines() + embedded_program_source();
        if (inject_error) source += "\n#line 1 \"inject_build_error\"\nthis is not OpenCL C (\n";
        program_ = build_program(context_.get(), device_.device, source, device_.c_version, device_.name);
        // Two kernels for one result (kernels/contribution.cl). On CPU devices, where a
        // work-item's vectors are SIMD lanes, `auto` picks per scene (set_scene): packets on small
        // trees, one ray at a time on large ones (kPacketMaxTriangles). Elsewhere (a work-item is
        // one SIMT lane, an 8-lane vector eight serial steps) `auto` means one ray at a time.
        const bool cpu = (device_.type & CL_DEVICE_TYPE_CPU) != 0;
        const bool want_ray = traversal == "ray" || traversal == "auto";
        const bool want_packet = traversal == "packet" || (traversal == "auto" && cpu);
        choose_by_scene_ = want_ray && want_packet;
        size_t kernel_max = SIZE_MAX, multiple = 1;
        for (int k = 0; k < 2; ++k) {
            if (!(k == kRay ? want_ray : want_packet)) continue;
            const char* name = k == kRay ? "contribution" : "contribution_packet";
            kernels_[k].reset(clCreateKernel(program_.get(), name, &err));
            check(err, k == kRay ? "clCreateKernel(contribution)" : "clCreateKernel(contribution_packet)");
            size_t most = 0, m = 1;
            check(clGetKernelWorkGroupInfo(kernels_[k].get(), device_.device, CL_KERNEL_WORK_GROUP_SIZE, sizeof most,
                                           &most, nullptr),
                  "clGetKernelWorkGroupInfo(CL_KERNEL_WORK_GROUP_SIZE)");
            check(clGetKernelWorkGroupInfo(kernels_[k].get(), device_.device,
                                           CL_KERNEL_PREFERRED_WORK_GROUP_SIZE_MULTIPLE, sizeof m, &m, nullptr),
                  "clGetKernelWorkGroupInfo(CL_KERNEL_PREFERRED_WORK_GROUP_SIZE_MULTIPLE)");
            kernel_max = std::min(kernel_max, most);
            multiple = std::max(multiple, m);
        }
        active_ = want_ray ? kRay : kPacket;
        size_t item_max[3] = {0, 0, 0};
        check(clGetDeviceInfo(device_.device, CL_DEVICE_MAX_WORK_ITEM_SIZES, sizeof item_max, item_max, nullptr),
              "clGetDeviceInfo(CL_DEVICE_MAX_WORK_ITEM_SIZES)");
        const size_t limit = std::max<size_t>(1, std::min({kernel_max, device_.max_work_group, item_max[0]}));
        if (work_group_ > limit)
            throw Failure(ILP_STATUS_INVALID_ARGUMENT,
                          "option work_group=" + std::to_string(work_group_) + ": '" + device_.name +
                              "' allows at most " + std::to_string(limit) + " for this estimator's kernels");
        if (work_group_ == 0) {
            // Never leave the local size to the driver: PoCL compiles a work-group function per
            // local size it derives from each global size (~0.6 s each), and the solver's calls
            // come in every shape. One fixed size, a multiple of the device's preferred multiple
            // (warp / wavefront / SIMD width) near 8, means one compile and coherent groups. 8, not
            // 64 as with one ray per work-item: a work-item is 64 rays now, and a one-light call
            // over 1,000 sensors is then 16 groups, which PoCL shares among its threads.
            multiple = std::max<size_t>(1, multiple);
            work_group_ = std::min(limit, multiple * std::max<size_t>(1, 8 / multiple));
        }
        cl_int derr = CL_SUCCESS;
        dummy_.reset(clCreateBuffer(context_.get(), CL_MEM_READ_WRITE, 64, nullptr, &derr));
        check(derr, "clCreateBuffer(placeholder)");
        warm_up();  // leaves every buffer argument at dummy_ until its setter replaces it
    }

    // The staging vectors below may still be read by a non-blocking write when a call ends early
    // (cancellation, error): they are members, and nothing frees them before the queue drains.
    ~OpenclEstimator() override {
        if (queue_) clFinish(queue_.get());
    }

    void set_profiles(const ilp_emission_profile* profiles, size_t count) override {
        ilp::plugin::EmissionProfiles copy;
        copy.assign(profiles, count);
        std::vector<cl_uint> header;
        std::vector<float> data;
        static_assert(ilp::plugin::EmissionProfiles::kZBins == 512, "kernels/contribution.cl's ILP_Z_BINS");
        for (const auto& t : copy.tables()) {
            // The SDK's derived arrays travel too, so the kernel looks up exactly as toward() does.
            const size_t more = t.gamma.size() * 4 + t.c_planes.size() + t.intensity.size() + t.z_start.size();
            if (data.size() + more > (size_t(1) << 24))  // offsets and z_start entries stay exact in float
                throw Failure(ILP_STATUS_INVALID_ARGUMENT, "set_profiles: tables too large for the device");
            auto put = [&](const std::vector<float>& v) {
                header.push_back(cl_uint(data.size()));
                data.insert(data.end(), v.begin(), v.end());
            };
            put(t.gamma);
            header.push_back(cl_uint(t.gamma.size()));
            put(t.c_planes);
            header.push_back(cl_uint(t.c_planes.size()));
            put(t.intensity);
            header.push_back(t.rotational ? 1u : 0u);
            put(t.cos_gamma);
            put(t.sin_gamma);
            put(t.gamma_width);
            put(std::vector<float>(t.z_start.begin(), t.z_start.end()));
        }
        if (header.empty()) {
            profile_header_.reset();
            profile_data_.reset();
        } else {
            BufferHandle h = upload(header.data(), header.size() * sizeof(cl_uint), "profile header");
            BufferHandle d = upload(data.data(), data.size() * sizeof(float), "profile tables");
            profile_header_ = std::move(h);
            profile_data_ = std::move(d);
        }
        set_buffer_arg(kArgProfileHeader, profile_header_ ? profile_header_.get() : dummy_.get());
        set_buffer_arg(kArgProfileData, profile_data_ ? profile_data_.get() : dummy_.get());
    }

    // Every device this process can see, so `ilp estimators` shows what platform= / device= can name.
    static std::string describe() {
        std::string reason;
        auto devices = enumerate_devices(&reason);
        std::string s =
            "OpenCL 1.2 kernels; options: platform=<index|name>, device=<index in its platform|name>, "
            "type=cpu|gpu|all, work_group=N (0 = auto), traversal=auto|packet|ray";
        if (devices.empty()) return s + "\n" + reason;
        return s + "\n" + describe_devices(devices);
    }

    // The descriptors arrive checked by the SDK's adapter (ilp/plugin_descriptors.hpp).
    void set_scene(const ilp_scene_desc& desc) override {
        FlatBvh bvh;
        try {
            bvh = build_bvh(desc.positions, desc.vertex_count, desc.indices, desc.triangle_count);
        } catch (const std::logic_error& e) {  // out_of_range, length_error: bad input
            throw Failure(ILP_STATUS_INVALID_ARGUMENT, std::string("set_scene: ") + e.what());
        }
        if (bvh.stack_need > kTraversalStackSize)
            throw Failure(ILP_STATUS_INTERNAL, "set_scene: BVH needs a deeper stack than the kernels have");
        BufferHandle nodes = upload(bvh.nodes.data(), bvh.nodes.size() * sizeof(BvhWideNode), "BVH nodes");
        BufferHandle tris = upload(bvh.packets.data(), bvh.packets.size() * sizeof(float), "triangles");
        nodes_ = std::move(nodes);
        tris_ = std::move(tris);
        node_count_ = cl_uint(bvh.nodes.size());
        if (choose_by_scene_) active_ = bvh.triangle_count <= kPacketMaxTriangles ? kPacket : kRay;
        set_buffer_arg(kArgNodes, nodes_.get());
        set_scalar_arg(kArgNodeCount, node_count_);
        set_buffer_arg(kArgTriangles, tris_.get());
    }

    void set_sensors(const ilp_sensor_desc* sensors, size_t count) override {
        if (count > size_t(UINT32_MAX) / 2)
            throw Failure(ILP_STATUS_INVALID_ARGUMENT, "set_sensors: too many sensors");
        std::vector<float> packed(8 * std::max<size_t>(count, 1), 0.0f);
        for (size_t i = 0; i < count; ++i)
            for (int k = 0; k < 3; ++k) {
                packed[8 * i + k] = sensors[i].position[k];
                packed[8 * i + 4 + k] = sensors[i].normal[k];
            }
        BufferHandle uploaded = upload(packed.data(), packed.size() * sizeof(float), "sensors");
        order_ = ilp::common::morton_order(packed.data(), count, 8);
        std::vector<cl_uint> whole(order_.begin(), order_.end());
        whole.resize(std::max<size_t>(count, 1), 0);
        BufferHandle order = upload(whole.data(), whole.size() * sizeof(cl_uint), "sensor order");
        sensors_ = std::move(uploaded);
        sensor_order_ = std::move(order);
        sensor_count_ = count;
        set_buffer_arg(kArgSensors, sensors_.get());
        order_first_ = order_count_ = size_t(-1);  // the next launch sets kArgOrder
    }

    void estimate(const ilp_estimate_args& args) override {
        const ilp_light_emission* emission = ilp::plugin::emission_of(args);
        const size_t ns = args.sensor_end - args.sensor_begin;
        if (args.std_error)  // exact up to float rounding: no Monte Carlo error
            std::fill(args.std_error, args.std_error + 3 * ns * args.light_count, 0.0f);
        if (ns == 0 || args.light_count == 0) return;

        // Tile the block: whole sensor rows where they fit, so each launch's output is one
        // contiguous slice of the host's buffer and reads back without a rectangle copy.
        const size_t max_pairs = std::max<size_t>(
            1, std::min<size_t>(kMaxPairsPerLaunch, size_t(device_.max_alloc / sizeof(float))));
        const size_t sensors_per_launch = std::min(ns, max_pairs);
        const size_t lights_per_launch = std::max<size_t>(1, max_pairs / sensors_per_launch);
        ensure_capacity(std::min(lights_per_launch, args.light_count), sensors_per_launch);

        // The host may cancel a long call (ilp_host_callbacks): asked before every launch.
        const ilp::plugin::Host host(args);
        // Everything enqueued by an earlier call that ended early has finished before the staging
        // vectors are overwritten (within a call, each launch ends on a blocking read).
        check(clFinish(queue_.get()), "clFinish");
        for (size_t l0 = 0; l0 < args.light_count; l0 += lights_per_launch) {
            const size_t nl = std::min(lights_per_launch, args.light_count - l0);
            // The launch's lights in Morton order (by_position[l]: the block row of the l-th).
            const std::vector<uint32_t> by_position = ilp::common::morton_order(args.lights + 3 * l0, nl, 3);
            // One float4 per light, its position; the fourth lane 0 (the kernel's float3
            // arithmetic carries it along, and a denormal there costs x86 assists: 12 %).
            light_stage_.assign(4 * nl, 0.0f);
            for (size_t l = 0; l < nl; ++l)
                std::memcpy(&light_stage_[4 * l], args.lights + 3 * (l0 + by_position[l]), 3 * sizeof(float));
            // Non-blocking: the in-order queue runs the kernel after the write, and the staging
            // vectors are members that outlive any command still reading them (see the destructor).
            check(clEnqueueWriteBuffer(queue_.get(), lights_.get(), CL_FALSE, 0, light_stage_.size() * sizeof(float),
                                       light_stage_.data(), 0, nullptr, nullptr),
                  "clEnqueueWriteBuffer(lights)");
            if (emission) {
                frame_stage_.assign(8 * nl, 0.0f);
                for (size_t l = 0; l < nl; ++l) {
                    const ilp_light_emission& e = emission[l0 + by_position[l]];
                    float* f = &frame_stage_[8 * l];
                    std::memcpy(f, e.nadir, 3 * sizeof(float));
                    f[3] = e.profile == ILP_ISOTROPIC ? -1.0f : float(e.profile);
                    std::memcpy(f + 4, e.c0, 3 * sizeof(float));
                }
                check(clEnqueueWriteBuffer(queue_.get(), frames_.get(), CL_FALSE, 0,
                                           frame_stage_.size() * sizeof(float), frame_stage_.data(), 0, nullptr,
                                           nullptr),
                      "clEnqueueWriteBuffer(frames)");
            }
            for (size_t s0 = 0; s0 < ns; s0 += sensors_per_launch) {
                const size_t nsl = std::min(sensors_per_launch, ns - s0);
                host.check_cancelled();
                launch(args.sensor_begin + s0, nsl, nl, emission != nullptr);
                read_output(args.irradiance + 3 * (l0 * ns + s0), ns, by_position.data(), nl, nsl);
            }
        }
    }

private:
    BufferHandle upload(const void* data, size_t bytes, const char* what) {
        if (bytes > device_.max_alloc)
            throw Failure(ILP_STATUS_OUT_OF_MEMORY, std::string("opencl: ") + what + " need " +
                                                        std::to_string(bytes) + " bytes, '" + device_.name +
                                                        "' allows " + std::to_string(device_.max_alloc) +
                                                        " per buffer");
        cl_int err = CL_SUCCESS;
        // CL_MEM_COPY_HOST_PTR, not USE_HOST_PTR: the data lives on the device, as it must on a
        // discrete GPU; the host copy can be freed at once.
        BufferHandle b(clCreateBuffer(context_.get(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, bytes,
                                      const_cast<void*>(data), &err));
        check(err, (std::string("clCreateBuffer(") + what + ")").c_str());
        return b;
    }

    // The kernel's arguments (kernels/contribution.cl). Buffers and the scene's node count are
    // set when they change (set_scene, set_sensors, set_profiles, a larger block); a launch sets
    // only the block's scalars, and the sensor order when the block's sensor range changes.
    enum : cl_uint {
        kArgNodes, kArgNodeCount, kArgTriangles, kArgSensors, kArgOrder, kArgSensorFirst, kArgSensorCount,
        kArgLights, kArgLightCount, kArgTNear, kArgOut, kArgEmissionOn, kArgFrames, kArgProfileHeader,
        kArgProfileData, kArgCount
    };

    // Both kernels take the same arguments: each is set on every kernel this estimator holds.
    void set_buffer_arg(cl_uint index, cl_mem buffer) {
        for (const KernelHandle& k : kernels_)
            if (k) check(clSetKernelArg(k.get(), index, sizeof(cl_mem), &buffer), "clSetKernelArg");
    }
    template <class T>
    void set_scalar_arg(cl_uint index, T value) {
        for (const KernelHandle& k : kernels_)
            if (k) check(clSetKernelArg(k.get(), index, sizeof(T), &value), "clSetKernelArg");
    }

    void ensure_capacity(size_t lights, size_t sensors) {
        cl_int err = CL_SUCCESS;
        if (lights > light_capacity_) {
            lights_.reset(clCreateBuffer(context_.get(), CL_MEM_READ_ONLY, 4 * sizeof(float) * lights, nullptr, &err));
            check(err, "clCreateBuffer(lights)");
            frames_.reset(clCreateBuffer(context_.get(), CL_MEM_READ_ONLY, 8 * sizeof(float) * lights, nullptr, &err));
            check(err, "clCreateBuffer(frames)");
            light_capacity_ = lights;
            set_buffer_arg(kArgLights, lights_.get());
            set_buffer_arg(kArgFrames, frames_.get());
        }
        if (lights * sensors > out_capacity_) {
            out_.reset(clCreateBuffer(context_.get(), CL_MEM_WRITE_ONLY, sizeof(float) * lights * sensors,
                                      nullptr, &err));
            check(err, "clCreateBuffer(irradiance)");
            out_capacity_ = lights * sensors;
            set_buffer_arg(kArgOut, out_.get());
        }
    }

    // The Morton order of the launch's sensors [first, first + count), as indices from `first`:
    // the whole set's order from set_sensors, or that order restricted to the range (uploaded
    // once per distinct range; the solver's calls mostly repeat one).
    void use_sensor_order(size_t first, size_t count) {
        if (first == order_first_ && count == order_count_) return;
        if (first == 0 && count == sensor_count_) {
            set_buffer_arg(kArgOrder, sensor_order_.get());
            launch_order_ = order_.data();
        } else {
            std::vector<cl_uint> sub;
            sub.reserve(count);
            for (uint32_t i : order_)
                if (i >= first && i < first + count) sub.push_back(cl_uint(i - first));
            if (sub.size() != count)
                throw Failure(ILP_STATUS_INVALID_ARGUMENT, "estimate: sensor range outside set_sensors");
            block_order_ = upload(sub.data(), sub.size() * sizeof(cl_uint), "sensor order");
            set_buffer_arg(kArgOrder, block_order_.get());
            block_order_host_.assign(sub.begin(), sub.end());
            launch_order_ = block_order_host_.data();
        }
        order_first_ = first;
        order_count_ = count;
    }

    // One empty launch at create time, so that a driver compiling lazily per local size (PoCL)
    // does it here, where the caller expects set-up cost, and not inside the first estimate().
    // Leaves every buffer argument at the placeholder and every scalar at 0 (tnear at kTNear).
    void warm_up() {
        cl_mem d = dummy_.get();
        for (cl_uint i : {kArgNodes, kArgTriangles, kArgSensors, kArgOrder, kArgLights, kArgOut, kArgFrames,
                          kArgProfileHeader, kArgProfileData})
            set_buffer_arg(i, d);
        for (cl_uint i : {kArgNodeCount, kArgSensorFirst, kArgSensorCount, kArgLightCount, kArgEmissionOn})
            set_scalar_arg(i, cl_uint(0));
        set_scalar_arg(kArgTNear, kTNear);
        static_assert(kArgCount == 15, "every argument is set above");
        size_t global[2] = {work_group_, 1}, local[2] = {work_group_, 1};
        for (const KernelHandle& k : kernels_)
            if (k)
                check(clEnqueueNDRangeKernel(queue_.get(), k.get(), 2, nullptr, global, local, 0, nullptr, nullptr),
                      "clEnqueueNDRangeKernel(warm-up)");
        check(clFinish(queue_.get()), "clFinish(warm-up)");
    }

    // Waits for the launch and copies its output into the host's block: the device holds one
    // value per pair, [light][sensor] in launch order (the lights' Morton order, the sensors'
    // order from use_sensor_order), so that a work-item's stores are contiguous; the host puts
    // each light's values into its row of the block at their sensors' columns, in all three
    // channels. A row is 12 bytes per sensor: the scattered writes stay in one cache-resident row.
    // Small outputs (the refinement's one-light calls) come back by one blocking read into a
    // staging vector: one command, where a map needs an unmap that the next call must wait for
    // (bench_opencl's one-light calls: 0.10-0.19 ms against 0.14-0.26 ms per call on PoCL).
    // Large ones are mapped, which on a CPU device copies nothing.
    void read_output(float* block, size_t row_stride, const uint32_t* light_rows, size_t lights, size_t sensors) {
        const size_t bytes = sizeof(float) * lights * sensors;
        const bool small = bytes <= kReadBackBytes;
        const float* src = nullptr;
        void* mapped = nullptr;
        if (small) {
            read_stage_.resize(lights * sensors);
            check(clEnqueueReadBuffer(queue_.get(), out_.get(), CL_TRUE, 0, bytes, read_stage_.data(), 0, nullptr,
                                      nullptr),
                  "clEnqueueReadBuffer(irradiance)");
            src = read_stage_.data();
        } else {
            cl_int err = CL_SUCCESS;
            mapped = clEnqueueMapBuffer(queue_.get(), out_.get(), CL_TRUE, CL_MAP_READ, 0, bytes, 0, nullptr, nullptr,
                                        &err);
            check(err, "clEnqueueMapBuffer(irradiance)");
            src = static_cast<const float*>(mapped);
        }
        const uint32_t* columns = launch_order_;
        for (size_t l = 0; l < lights; ++l) {
            float* row = block + 3 * row_stride * size_t(light_rows[l]);
            const float* v = src + l * sensors;
            for (size_t i = 0; i < sensors; ++i) {
                float* o = row + 3 * size_t(columns[i]);
                o[0] = v[i];
                o[1] = v[i];
                o[2] = v[i];
            }
        }
        if (mapped)
            check(clEnqueueUnmapMemObject(queue_.get(), out_.get(), mapped, 0, nullptr, nullptr),
                  "clEnqueueUnmapMemObject(irradiance)");
    }

    void launch(size_t sensor_first, size_t sensors, size_t lights, bool with_emission) {
        use_sensor_order(sensor_first, sensors);
        set_scalar_arg(kArgSensorFirst, cl_uint(sensor_first));
        set_scalar_arg(kArgSensorCount, cl_uint(sensors));
        set_scalar_arg(kArgLightCount, cl_uint(lights));
        // Without profiles the emission buffers are never read.
        set_scalar_arg(kArgEmissionOn, with_emission ? 1u : 0u);
        const size_t items = (sensors + kSensorsPerItem - 1) / kSensorsPerItem;
        size_t global[2] = {(items + work_group_ - 1) / work_group_ * work_group_,
                            (lights + kLightsPerItem - 1) / kLightsPerItem};
        size_t local[2] = {work_group_, 1};
        check(clEnqueueNDRangeKernel(queue_.get(), kernels_[active_].get(), 2, nullptr, global, local, 0, nullptr,
                                     nullptr),
              "clEnqueueNDRangeKernel(contribution)");
    }

    DeviceInfo device_;
    size_t work_group_ = 0;
    static constexpr int kRay = 0, kPacket = 1;
    ContextHandle context_;
    QueueHandle queue_;
    ProgramHandle program_;
    KernelHandle kernels_[2];      // contribution, contribution_packet: those the options allow
    int active_ = kRay;            // the one estimate() launches
    bool choose_by_scene_ = false;  // traversal=auto on a CPU device: set_scene picks
    BufferHandle nodes_, tris_, sensors_, sensor_order_, block_order_, lights_, out_;
    BufferHandle frames_, profile_header_, profile_data_, dummy_;
    cl_uint node_count_ = 0;
    size_t light_capacity_ = 0, out_capacity_ = 0;
    size_t sensor_count_ = 0;
    std::vector<uint32_t> order_;                     // sensor indices in Morton order of their positions
    size_t order_first_ = size_t(-1), order_count_ = size_t(-1);  // the range kArgOrder holds
    std::vector<uint32_t> block_order_host_;          // the host side of block_order_
    const uint32_t* launch_order_ = nullptr;          // the order kArgOrder holds (order_ or block_order_host_)
    std::vector<float> light_stage_, frame_stage_;    // host sides of the non-blocking writes
    std::vector<float> read_stage_;                   // read_output's small outputs
};

}  // namespace

ILP_EXPORT_ESTIMATOR(OpenclEstimator, "opencl", "1.0.0",
                     "direct light with exact visibility (OpenCL 1.2 kernels, BVH shadow rays)",
                     ILP_CAP_EMISSION_PROFILES)
