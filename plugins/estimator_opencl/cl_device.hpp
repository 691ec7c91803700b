// What OpenCL platforms and devices this process sees, and which one the options select.
#pragma once
#include <CL/cl.h>

#include <cstdint>
#include <string>
#include <vector>

namespace ilp::opencl {

struct DeviceInfo {
    size_t platform_index = 0;  // as clGetPlatformIDs orders them (what clinfo -l shows)
    size_t device_index = 0;    // within its platform
    cl_platform_id platform = nullptr;
    cl_device_id device = nullptr;
    std::string platform_name, platform_vendor, platform_version;
    std::string name, vendor, version, c_version, driver_version;
    cl_device_type type = 0;
    cl_uint compute_units = 0;
    cl_ulong global_memory = 0;
    cl_ulong max_alloc = 0;
    size_t max_work_group = 0;
    bool available = false, compiler_available = false;
};

std::string device_type_name(cl_device_type type);

// Every device of every platform. Never throws for "no platform": returns an empty list and,
// when asked, the reason (e.g. the ICD loader found no platform).
std::vector<DeviceInfo> enumerate_devices(std::string* reason = nullptr);

// One line per device, for `ilp estimators` and for error messages.
std::string describe_devices(const std::vector<DeviceInfo>& devices);
std::string describe_device(const DeviceInfo& d);

struct DeviceSelection {
    std::string platform;  // "" | index | name or vendor substring (case-insensitive)
    std::string device;    // "" | index within its platform | name substring
    std::string type;      // "all" | "cpu" | "gpu" | "accelerator"
};

// The device the options select: throws Failure(UNSUPPORTED) naming the option that excluded
// everything and listing the devices seen. Among several matches a GPU is preferred, then an
// accelerator, then a CPU, then enumeration order.
DeviceInfo select_device(const DeviceSelection& selection);

}  // namespace ilp::opencl
