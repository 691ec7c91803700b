#include "cl_program.hpp"

#include <cstdio>
#include <vector>

#include "estimator_opencl_embedded.hpp"

namespace ilp::opencl {

const char* cl_error_name(cl_int code) {
    switch (code) {
#define ILP_CL_CASE(x) \
    case x:            \
        return #x;
        ILP_CL_CASE(CL_DEVICE_NOT_FOUND)
        ILP_CL_CASE(CL_DEVICE_NOT_AVAILABLE)
        ILP_CL_CASE(CL_COMPILER_NOT_AVAILABLE)
        ILP_CL_CASE(CL_MEM_OBJECT_ALLOCATION_FAILURE)
        ILP_CL_CASE(CL_OUT_OF_RESOURCES)
        ILP_CL_CASE(CL_OUT_OF_HOST_MEMORY)
        ILP_CL_CASE(CL_BUILD_PROGRAM_FAILURE)
        ILP_CL_CASE(CL_INVALID_VALUE)
        ILP_CL_CASE(CL_INVALID_DEVICE)
        ILP_CL_CASE(CL_INVALID_CONTEXT)
        ILP_CL_CASE(CL_INVALID_COMMAND_QUEUE)
        ILP_CL_CASE(CL_INVALID_MEM_OBJECT)
        ILP_CL_CASE(CL_INVALID_BUILD_OPTIONS)
        ILP_CL_CASE(CL_INVALID_PROGRAM)
        ILP_CL_CASE(CL_INVALID_PROGRAM_EXECUTABLE)
        ILP_CL_CASE(CL_INVALID_KERNEL_NAME)
        ILP_CL_CASE(CL_INVALID_KERNEL)
        ILP_CL_CASE(CL_INVALID_ARG_INDEX)
        ILP_CL_CASE(CL_INVALID_ARG_VALUE)
        ILP_CL_CASE(CL_INVALID_ARG_SIZE)
        ILP_CL_CASE(CL_INVALID_KERNEL_ARGS)
        ILP_CL_CASE(CL_INVALID_WORK_DIMENSION)
        ILP_CL_CASE(CL_INVALID_WORK_GROUP_SIZE)
        ILP_CL_CASE(CL_INVALID_WORK_ITEM_SIZE)
        ILP_CL_CASE(CL_INVALID_GLOBAL_OFFSET)
        ILP_CL_CASE(CL_INVALID_BUFFER_SIZE)
        ILP_CL_CASE(CL_INVALID_GLOBAL_WORK_SIZE)
        ILP_CL_CASE(CL_INVALID_OPERATION)
#undef ILP_CL_CASE
        default: {
            // Not thread-safe in the unlikely default case; only used to format messages.
            static thread_local char buf[32];
            std::snprintf(buf, sizeof buf, "error %d", int(code));
            return buf;
        }
    }
}

std::string embedded_program_source() {
    std::string source;
    for (size_t i = 0; i < opencl_kernels::embedded_file_count; ++i) {
        const auto& f = opencl_kernels::embedded_files[i];
        // #line keeps build-log positions pointing into the right .cl file.
        source += "#line 1 \"" + std::string(f.name) + "\"\n";
        source.append(f.text, f.size);
        source += "\n";
    }
    return source;
}

ProgramHandle build_program(cl_context context, cl_device_id device, const std::string& source,
                            const std::string& c_version, const std::string& device_name) {
    const char* text = source.c_str();
    size_t length = source.size();
    cl_int err = CL_SUCCESS;
    ProgramHandle program(clCreateProgramWithSource(context, 1, &text, &length, &err));
    check(err, "clCreateProgramWithSource");
    // Ask for 1.2 explicitly where the device offers it, so nothing newer slips into the
    // kernels unnoticed on drivers that default to a later standard.
    int major = 0, minor = 0;
    std::string options = "-cl-std=CL1.2";
    if (std::sscanf(c_version.c_str(), "OpenCL C %d.%d", &major, &minor) == 2 &&
        major * 10 + minor < 12)
        options.clear();
    err = clBuildProgram(program.get(), 1, &device, options.c_str(), nullptr, nullptr);
    if (err != CL_SUCCESS) {
        size_t size = 0;
        std::string log;
        if (clGetProgramBuildInfo(program.get(), device, CL_PROGRAM_BUILD_LOG, 0, nullptr, &size) ==
                CL_SUCCESS &&
            size > 1) {
            log.resize(size);
            clGetProgramBuildInfo(program.get(), device, CL_PROGRAM_BUILD_LOG, size, &log[0], nullptr);
            log.resize(log.find('\0') == std::string::npos ? log.size() : log.find('\0'));
        }
        // The host's message buffer is finite: keep the head of the log, where the first error is.
        const size_t keep = 1500;
        if (log.size() > keep) log = log.substr(0, keep) + "\n[build log truncated]";
        throw ilp::plugin::Failure(ILP_STATUS_DEVICE_ERROR,
                                   std::string("opencl: kernel build failed on '") + device_name +
                                       "' (" + cl_error_name(err) + "); build log:\n" +
                                       (log.empty() ? "(empty)" : log));
    }
    return program;
}

}  // namespace ilp::opencl
