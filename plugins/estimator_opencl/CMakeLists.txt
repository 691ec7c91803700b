# estimator_opencl: direct-light contribution matrix computed by OpenCL 1.2 kernels (PoCL's CPU
# device on the build machines, any GPU driver elsewhere). Kernels are embedded at build time.
find_package(OpenCL)
if(NOT OpenCL_FOUND)
  message(WARNING "OpenCL not found (Debian: ocl-icd-opencl-dev opencl-headers): "
                  "estimator_opencl is not built")
  return()
endif()

include(IlpEmbedKernels)
ilp_add_estimator_plugin(estimator_opencl
  SOURCES opencl_estimator.cpp bvh_builder.cpp cl_device.cpp cl_program.cpp
  LIBRARIES OpenCL::OpenCL ilp_plugin_common)
# Order matters: the host concatenates the files in this order into one program.
ilp_embed_kernels(estimator_opencl NAMESPACE ilp::opencl_kernels
  FILES kernels/ray_triangle.cl kernels/bvh_occlusion.cl kernels/bvh_packet.cl kernels/contribution.cl)
target_compile_definitions(estimator_opencl PRIVATE CL_TARGET_OPENCL_VERSION=120)
