#include "cl_device.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>

#include "cl_handles.hpp"

namespace ilp::opencl {
namespace {

std::string platform_string(cl_platform_id p, cl_platform_info what) {
    size_t size = 0;
    if (clGetPlatformInfo(p, what, 0, nullptr, &size) != CL_SUCCESS || size == 0) return "?";
    std::string s(size, '\0');
    if (clGetPlatformInfo(p, what, size, &s[0], nullptr) != CL_SUCCESS) return "?";
    s.resize(s.find('\0') == std::string::npos ? s.size() : s.find('\0'));
    return s;
}

std::string device_string(cl_device_id d, cl_device_info what) {
    size_t size = 0;
    if (clGetDeviceInfo(d, what, 0, nullptr, &size) != CL_SUCCESS || size == 0) return "?";
    std::string s(size, '\0');
    if (clGetDeviceInfo(d, what, size, &s[0], nullptr) != CL_SUCCESS) return "?";
    s.resize(s.find('\0') == std::string::npos ? s.size() : s.find('\0'));
    return s;
}

template <class T>
T device_value(cl_device_id d, cl_device_info what) {
    T v{};
    if (clGetDeviceInfo(d, what, sizeof(T), &v, nullptr) != CL_SUCCESS) return T{};
    return v;
}

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

bool is_index(const std::string& s) {
    return !s.empty() && s.size() < 6 &&
           std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

bool contains(const std::string& haystack, const std::string& needle) {
    return lower(haystack).find(lower(needle)) != std::string::npos;
}

int preference(cl_device_type t) {
    if (t & CL_DEVICE_TYPE_GPU) return 0;
    if (t & CL_DEVICE_TYPE_ACCELERATOR) return 1;
    if (t & CL_DEVICE_TYPE_CPU) return 2;
    return 3;
}

}  // namespace

std::string device_type_name(cl_device_type type) {
    std::string s;
    auto add = [&](cl_device_type bit, const char* name) {
        if (type & bit) s += (s.empty() ? "" : "+") + std::string(name);
    };
    add(CL_DEVICE_TYPE_CPU, "cpu");
    add(CL_DEVICE_TYPE_GPU, "gpu");
    add(CL_DEVICE_TYPE_ACCELERATOR, "accelerator");
    add(CL_DEVICE_TYPE_CUSTOM, "custom");
    return s.empty() ? "other" : s;
}

std::vector<DeviceInfo> enumerate_devices(std::string* reason) {
    std::vector<DeviceInfo> out;
    cl_uint np = 0;
    cl_int err = clGetPlatformIDs(0, nullptr, &np);
    if (err != CL_SUCCESS || np == 0) {
        // -1001 is CL_PLATFORM_NOT_FOUND_KHR: the ICD loader found no installed platform.
        if (reason)
            *reason = err == CL_SUCCESS || err == -1001
                          ? "no OpenCL platform found (is an ICD installed, e.g. pocl-opencl-icd?)"
                          : std::string("clGetPlatformIDs failed: ") + cl_error_name(err);
        return out;
    }
    std::vector<cl_platform_id> platforms(np);
    if (clGetPlatformIDs(np, platforms.data(), nullptr) != CL_SUCCESS) return out;
    for (cl_uint pi = 0; pi < np; ++pi) {
        cl_uint nd = 0;
        if (clGetDeviceIDs(platforms[pi], CL_DEVICE_TYPE_ALL, 0, nullptr, &nd) != CL_SUCCESS || nd == 0)
            continue;
        std::vector<cl_device_id> devices(nd);
        if (clGetDeviceIDs(platforms[pi], CL_DEVICE_TYPE_ALL, nd, devices.data(), nullptr) != CL_SUCCESS)
            continue;
        for (cl_uint di = 0; di < nd; ++di) {
            DeviceInfo d;
            d.platform_index = pi;
            d.device_index = di;
            d.platform = platforms[pi];
            d.device = devices[di];
            d.platform_name = platform_string(platforms[pi], CL_PLATFORM_NAME);
            d.platform_vendor = platform_string(platforms[pi], CL_PLATFORM_VENDOR);
            d.platform_version = platform_string(platforms[pi], CL_PLATFORM_VERSION);
            d.name = device_string(devices[di], CL_DEVICE_NAME);
            d.vendor = device_string(devices[di], CL_DEVICE_VENDOR);
            d.version = device_string(devices[di], CL_DEVICE_VERSION);
            d.c_version = device_string(devices[di], CL_DEVICE_OPENCL_C_VERSION);
            d.driver_version = device_string(devices[di], CL_DRIVER_VERSION);
            d.type = device_value<cl_device_type>(devices[di], CL_DEVICE_TYPE);
            d.compute_units = device_value<cl_uint>(devices[di], CL_DEVICE_MAX_COMPUTE_UNITS);
            d.global_memory = device_value<cl_ulong>(devices[di], CL_DEVICE_GLOBAL_MEM_SIZE);
            d.max_alloc = device_value<cl_ulong>(devices[di], CL_DEVICE_MAX_MEM_ALLOC_SIZE);
            d.max_work_group = device_value<size_t>(devices[di], CL_DEVICE_MAX_WORK_GROUP_SIZE);
            d.available = device_value<cl_bool>(devices[di], CL_DEVICE_AVAILABLE) != CL_FALSE;
            d.compiler_available = device_value<cl_bool>(devices[di], CL_DEVICE_COMPILER_AVAILABLE) != CL_FALSE;
            out.push_back(std::move(d));
        }
    }
    if (out.empty() && reason) *reason = "OpenCL platforms found, but none has a device";
    return out;
}

std::string describe_device(const DeviceInfo& d) {
    char mem[32];
    std::snprintf(mem, sizeof mem, "%.1f GiB", double(d.global_memory) / (1024.0 * 1024.0 * 1024.0));
    std::string s = "platform " + std::to_string(d.platform_index) + " '" + d.platform_name + "' (" +
                    d.platform_vendor + "), device " + std::to_string(d.device_index) + " '" + d.name +
                    "' (" + d.vendor + "): " + device_type_name(d.type) + ", " +
                    std::to_string(d.compute_units) + " compute units, " + mem + ", " + d.version;
    if (!d.available) s += " [not available]";
    if (!d.compiler_available) s += " [no compiler]";
    return s;
}

std::string describe_devices(const std::vector<DeviceInfo>& devices) {
    std::string s;
    for (const auto& d : devices) s += (s.empty() ? "" : "\n") + describe_device(d);
    return s;
}

DeviceInfo select_device(const DeviceSelection& sel) {
    std::string reason;
    std::vector<DeviceInfo> all = enumerate_devices(&reason);
    if (all.empty()) throw ilp::plugin::Failure(ILP_STATUS_UNSUPPORTED, "opencl: " + reason);
    auto listing = [&] { return "; devices seen:\n" + describe_devices(all); };

    cl_device_type want = CL_DEVICE_TYPE_ALL;
    std::string type = lower(sel.type);
    if (type == "cpu") want = CL_DEVICE_TYPE_CPU;
    else if (type == "gpu") want = CL_DEVICE_TYPE_GPU;
    else if (type == "accelerator") want = CL_DEVICE_TYPE_ACCELERATOR;
    else if (type != "all" && !type.empty())
        throw ilp::plugin::Failure(ILP_STATUS_INVALID_ARGUMENT,
                                   "option type=" + sel.type + ": expected cpu, gpu, accelerator or all");

    std::vector<DeviceInfo> match;
    for (const auto& d : all) {
        if (!sel.platform.empty()) {
            bool ok = is_index(sel.platform) ? d.platform_index == std::stoul(sel.platform)
                                             : contains(d.platform_name, sel.platform) ||
                                                   contains(d.platform_vendor, sel.platform);
            if (!ok) continue;
        }
        if (!sel.device.empty()) {
            bool ok = is_index(sel.device) ? d.device_index == std::stoul(sel.device)
                                           : contains(d.name, sel.device) || contains(d.vendor, sel.device);
            if (!ok) continue;
        }
        if (!(d.type & want)) continue;
        match.push_back(d);
    }
    if (match.empty()) {
        std::string what;
        if (!sel.platform.empty()) what += "platform=" + sel.platform;
        if (!sel.device.empty()) what += (what.empty() ? "" : ", ") + std::string("device=") + sel.device;
        if (!type.empty() && type != "all") what += (what.empty() ? "" : ", ") + std::string("type=") + sel.type;
        throw ilp::plugin::Failure(ILP_STATUS_UNSUPPORTED,
                                   "opencl: no OpenCL device matches option " + what + listing());
    }
    std::stable_sort(match.begin(), match.end(), [](const DeviceInfo& a, const DeviceInfo& b) {
        if (a.available != b.available) return a.available;
        return preference(a.type) < preference(b.type);
    });
    const DeviceInfo& d = match.front();
    if (!d.available || !d.compiler_available)
        throw ilp::plugin::Failure(ILP_STATUS_UNSUPPORTED,
                                   "opencl: selected device cannot run kernels: " + describe_device(d));
    return d;
}

}  // namespace ilp::opencl
