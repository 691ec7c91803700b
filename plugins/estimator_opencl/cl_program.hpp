// Building the embedded kernels for one device: the whole program is the embedded .cl files
// concatenated in CMake order, compiled once per estimator instance. PoCL also keeps a disk
// cache of compiled kernels (POCL_CACHE_DIR, default ~/.cache/pocl/kcache), so only the first
// build on a machine pays for LLVM code generation.
#pragma once
#include <string>

#include "cl_handles.hpp"

namespace ilp::opencl {

std::string embedded_program_source();

// Throws Failure(DEVICE_ERROR) with the build log when compilation fails.
ProgramHandle build_program(cl_context context, cl_device_id device, const std::string& source,
                            const std::string& c_version, const std::string& device_name);

}  // namespace ilp::opencl
