#!/usr/bin/env bash
# The whole test suite under AddressSanitizer + UndefinedBehaviorSanitizer (ILP_SANITIZE=ON),
# -O1 with line tables so that reports carry file:line. Leak detection stays on; the only known leaks
# are third-party ones, listed (with why) in scripts/lsan.supp.
#
#   scripts/sanitize.sh                 configure, build, run every test
#   BUILD_DIR=... JOBS=... scripts/sanitize.sh
#   scripts/sanitize.sh -R 'hostile'    extra arguments go to ctest (e.g. a subset)
#
# Tests whose name mentions OpenCL are excluded: PoCL compiles kernels with its bundled LLVM at run time, which
# under ASan costs minutes per kernel build and reports allocations inside libLLVM/libpocl that
# we cannot fix; the OpenCL plugin's host code is still built with the sanitizers, and its own
# conformance job runs without them. Set ILP_SANITIZE_OPENCL=1 to include them anyway.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BUILD_DIR=${BUILD_DIR:-build-asan}
JOBS=${JOBS:-$(nproc)}

source scripts/cpu_times.sh
# A unity build, as in scripts/test.sh (cmake/IlpUnity.cmake says why and how).
# The bench programs are left out (the normal build compiles them with -Werror; no test runs them):
# they are a third of the compile time.
# -O1 -g1 (line tables only) as ASan's documentation advises: reports still name file:line, and it
# compiles in half the time of -O2 -g (measured: refine.cpp 22 s against 52 s CPU).
# The test driver alone at -O0 (ILP_TESTS_OPTIMIZATION; still instrumented, still with line
# tables): under ASan at -O1 it was most of this build. Measured on fresh clones (CPU s):
# driver at -O1: build 500, tests 248; at -O0: build 282, tests 345. The tests get slower because
# libilp.so binds to the driver's copies of the template and inline functions both define (ELF
# interposition; the driver exports them because libilp.so references them): Eigen's matrix
# product kernels (gebp_kernel, gemm_pack_*, general_matrix_vector_product) among them, so
# unoptimised code runs in the solver's loops ("continuous search": 15 s CPU; 8 s with the
# driver built -fvisibility=hidden, not adopted yet, not run through the whole suite). The
# compile saving is still twice the loss. libilp, the CLI and the plugins stay at -O1.
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" \
    -DILP_SANITIZE=ON -DILP_WERROR=ON -DILP_BUILD_BENCH=OFF -DILP_UNITY_BUILD=ON -DILP_TESTS_OPTIMIZATION=-O0 >/dev/null
cmake --build "$BUILD_DIR" -j"$JOBS"
cpu_phase "sanitizer build"

# detect_leaks=1: libilp's own allocations must all be freed. The CLI runs that the tests spawn
# inherit these variables, so they are checked too.
#
# The one third-party leak: every PluginRegistry scan loads estimator_opencl.so, whose OpenCL ICD
# loader (libOpenCL.so.1, ocl-icd) keeps its vendor list for the life of the process and never
# frees it; when the plugin is unloaded the loader goes with it, the list becomes unreachable and
# LeakSanitizer reports 77 bytes in 3 blocks from "<unknown module>", which no suppression can
# name. Preloading the loader keeps it resident (as in any real host), so its list stays
# reachable and any leak that remains is ours, with symbols.
icd=$(ldconfig -p | grep -o '/[^ ]*libOpenCL\.so\.1$' | head -1 || true)
# The ASan runtime must come first in the preload list (ASan refuses to start otherwise).
asan_rt=$(${CXX:-c++} -print-file-name=libasan.so)
preload=${LD_PRELOAD:-}
if [[ -n "$icd" ]]; then preload="$asan_rt:$icd${preload:+:$preload}"; fi
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export LSAN_OPTIONS="suppressions=$ROOT/scripts/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"

exclude=()
if [[ "${ILP_SANITIZE_OPENCL:-0}" != 1 ]]; then exclude=(-E 'opencl'); fi
cd "$BUILD_DIR"
status=0
# Only the test run gets the preload: this script's own tools (awk, mktemp) are no ASan programs.
LD_PRELOAD="$preload" ctest --output-on-failure -j"$JOBS" --timeout 1800 "${exclude[@]}" "$@" || status=$?
cpu_phase "sanitizer tests"
cpu_report "sanitize ($BUILD_DIR)"
exit $status
