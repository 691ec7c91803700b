# Sourced by scripts/test.sh and scripts/sanitize.sh: which tests cannot run against the
# instrumented (ASan + UBSan) build, as a CTest regular expression over test names.
#
# - python.pytest, blender.*: an instrumented extension module cannot load into the
#   uninstrumented Python and Blender interpreters.
# - every test whose name mentions OpenCL: PoCL compiles kernels with its bundled LLVM at run
#   time, which under ASan costs minutes per kernel build and reports allocations inside
#   libLLVM/libpocl that we cannot fix. The OpenCL plugin's host code is still built with the
#   sanitizers (ILP_SANITIZE_OPENCL=1 runs these tests there too).
#
# scripts/test.sh runs these against the Release build and every other test once, against the
# instrumented library, CLI and plugins (scripts/sanitize.sh).
ilp_uninstrumented_tests='python\.pytest|blender\.'
if [[ "${ILP_SANITIZE_OPENCL:-0}" != 1 ]]; then ilp_uninstrumented_tests="$ilp_uninstrumented_tests|opencl"; fi
