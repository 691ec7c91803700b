// RAII ownership of OpenCL objects and the one way this plugin turns an OpenCL error code into
// an exception the SDK boundary reports (ILP_STATUS_DEVICE_ERROR with the call and code name).
#pragma once
#include <CL/cl.h>

#include <string>
#include <utility>

#include "ilp/plugin.hpp"

namespace ilp::opencl {

const char* cl_error_name(cl_int code);

inline void check(cl_int code, const char* what) {
    if (code != CL_SUCCESS)
        // Not CL_OUT_OF_RESOURCES: GPU drivers also report a faulting or timed-out kernel so.
        throw ilp::plugin::Failure(code == CL_OUT_OF_HOST_MEMORY || code == CL_MEM_OBJECT_ALLOCATION_FAILURE
                                       ? ILP_STATUS_OUT_OF_MEMORY
                                       : ILP_STATUS_DEVICE_ERROR,
                                   std::string("OpenCL ") + what + " failed: " + cl_error_name(code));
}

template <class T, cl_int (*Release)(T)>
class Handle {
public:
    Handle() = default;
    explicit Handle(T h) : h_(h) {}
    ~Handle() { reset(); }
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    Handle(Handle&& o) noexcept : h_(std::exchange(o.h_, nullptr)) {}
    Handle& operator=(Handle&& o) noexcept {
        if (this != &o) {
            reset();
            h_ = std::exchange(o.h_, nullptr);
        }
        return *this;
    }
    void reset(T h = nullptr) {
        if (h_) Release(h_);
        h_ = h;
    }
    T get() const { return h_; }
    explicit operator bool() const { return h_ != nullptr; }

private:
    T h_ = nullptr;
};

using ContextHandle = Handle<cl_context, clReleaseContext>;
using QueueHandle = Handle<cl_command_queue, clReleaseCommandQueue>;
using ProgramHandle = Handle<cl_program, clReleaseProgram>;
using KernelHandle = Handle<cl_kernel, clReleaseKernel>;
using BufferHandle = Handle<cl_mem, clReleaseMemObject>;

}  // namespace ilp::opencl
