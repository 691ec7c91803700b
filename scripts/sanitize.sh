#!/usr/bin/env bash
# The whole test suite against libilp, its CLI and its plugins built with AddressSanitizer +
# UndefinedBehaviorSanitizer (ILP_SANITIZE=ON), -O1 with line tables so that reports carry
# file:line. Leak detection stays on; the only known leaks are third-party ones, listed (with why)
# in scripts/lsan.supp.
#
#   scripts/sanitize.sh                 build the instrumented library, CLI and plugins, run every test
#   BUILD_DIR=... DRIVER_BUILD=... JOBS=... scripts/sanitize.sh
#   scripts/sanitize.sh -R 'hostile'    extra arguments go to ctest (e.g. a subset)
#
# The test driver is the one of the normal build (DRIVER_BUILD, default build-test, built here
# with scripts/test.sh's flags when it is missing): the code under test is libilp, the CLI and the
# plugins, and those are what this script builds instrumented. The driver finds them through
# LD_LIBRARY_PATH (libilp: it wins over the driver's RUNPATH), ILP_TEST_CLI and ILP_TEST_PLUGINS
# (tests/support/test_paths.hpp.in); the bench programs the tests run resolve libilp the same way.
# So the suite is compiled once and run twice, and the driver's own code (assertions, reference
# computations) runs at its normal speed; libilp binds its own functions
# (-Bsymbolic-functions), so none of the driver's uninstrumented copies of shared inline code
# run inside it. Measured on a fresh clone (CPU s): the earlier instrumented driver cost 110 s of
# compile and made the suite's run slower.
#
# The tests that cannot run instrumented (Python, Blender, OpenCL) are left out here; the list and
# why is in scripts/test_split.sh, and scripts/test.sh runs them against the Release build.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
BUILD_DIR=${BUILD_DIR:-build-asan}
DRIVER_BUILD=${DRIVER_BUILD:-build-test}
JOBS=${JOBS:-$(nproc)}

source scripts/cpu_times.sh
source scripts/test_split.sh
if [[ ! -x "$DRIVER_BUILD/bin/ilp_tests" ]]; then
    BUILD_DIR="$DRIVER_BUILD" bash scripts/build.sh -DILP_WERROR=ON -DILP_UNITY_BUILD=ON -DILP_TESTS_OPTIMIZATION=-Og -DILP_BENCH_OPTIMIZATION=-Og
fi
DRIVER_BUILD=$(cd "$DRIVER_BUILD" && pwd)
# A unity build, as in scripts/test.sh (cmake/IlpUnity.cmake says why and how), of the library,
# the CLI and the plugins, and the driver of the tests of internals: ilp_tests_internal carries
# the library's objects, so it is linked here from this tree's instrumented objects and the test
# objects the driver's build already compiled (ILP_TESTS_INTERNAL_OBJECTS_FROM, see
# tests/CMakeLists.txt: the library's copy of any shared inline code wins); tests/CMakeLists.txt
# labels its tests "internal". The fixture plugins the tests load are the driver build's: they
# are deliberately broken plugins for the loader's tests, not code under test. -O1 -g1 (line
# tables only) as ASan's documentation advises: reports still name file:line, and it compiles in
# half the time of -O2 -g (measured: refine.cpp 22 s against 52 s CPU).
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=RelWithDebInfo "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g1 -DNDEBUG" \
    -DILP_SANITIZE=ON -DILP_WERROR=ON -DILP_BUILD_TESTS=ON -DILP_BUILD_BENCH=OFF -DILP_UNITY_BUILD=ON \
    "-DILP_TESTS_INTERNAL_OBJECTS_FROM=$DRIVER_BUILD" >/dev/null
targets=(ilp ilp_cli estimator_direct estimator_pathtrace ilp_tests_internal)
if grep -q '^ILP_BUILD_OPENCL:BOOL=ON' "$BUILD_DIR/CMakeCache.txt"; then targets+=(estimator_opencl); fi
cmake --build "$BUILD_DIR" -j"$JOBS" --target "${targets[@]}"
BUILD_DIR=$(cd "$BUILD_DIR" && pwd)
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
# The test driver and the bench programs are not instrumented, so the runtime must be preloaded
# for them in any case.
preload="$asan_rt${icd:+:$icd}${LD_PRELOAD:+:$LD_PRELOAD}"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:strict_string_checks=1:detect_stack_use_after_return=1:check_initialization_order=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export LSAN_OPTIONS="suppressions=$ROOT/scripts/lsan.supp:print_suppressions=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"

status=0
# Only the test runs get the preload: this script's own tools (awk, mktemp) are no ASan programs.
# The tests of the public API run from the normal build's driver, against the instrumented
# libilp, CLI and plugins; the tests of internals from this build's driver (its library objects
# instrumented).
# Both drivers run the instrumented CLI and plugins (tests/support/test_paths.hpp.in).
export ILP_TEST_CLI="$BUILD_DIR/bin/ilp" ILP_TEST_PLUGINS="$BUILD_DIR/lib/ilp/plugins" ILP_TEST_SANITIZED=1
(cd "$DRIVER_BUILD" &&
 LD_PRELOAD="$preload" LD_LIBRARY_PATH="$BUILD_DIR/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}" \
    ctest --output-on-failure -j"$JOBS" --timeout 1800 -E "$ilp_release_tests" -LE internal "$@") || status=$?
(cd "$BUILD_DIR" &&
 LD_PRELOAD="$preload" ILP_TEST_BUILD_PLUGINS="$ILP_TEST_PLUGINS" \
    ctest --output-on-failure -j"$JOBS" --timeout 1800 -E "$ilp_release_tests" -L internal "$@") || status=$?
cpu_phase "sanitizer tests"
cpu_report "sanitize ($BUILD_DIR)"
exit $status
