#!/usr/bin/env bash
# Quick start, command 2 (and CI): install dependencies, build with warnings as errors, check the
# installed SDK, and run every test once:
#  - the C++ suite against libilp, the CLI and the plugins built with AddressSanitizer +
#    UndefinedBehaviorSanitizer (scripts/sanitize.sh: the Release build's test driver, pointed at
#    the instrumented binaries, so the suite compiles once);
#  - against the Release build (which is also what check-install installs): the tests that cannot
#    run instrumented (Python, Blender, OpenCL) and the few that repeat the solver at scale on the
#    real scenes (scripts/test_split.sh names them and says why).
# ILP_SKIP_SANITIZE=1 runs the whole suite against the Release build instead (quicker locally).
#
# Why each test once, not the whole suite twice: the two runs found the same failures, and the
# instrumented one finds more (memory and undefined-behaviour errors), while the second run
# doubled the command's cost. The Release build is still compiled with -Werror and is what the
# quick start, the Python and Blender tests, the OpenCL conformance and check-install use.
#
# Both builds are unity builds (ILP_UNITY_BUILD, see cmake/IlpUnity.cmake): compiling is most of
# this script's CPU time, and most of a file's compile time is the headers it shares with its
# neighbours. At the end it prints the CPU seconds (user + sys) of each phase
# (scripts/cpu_times.sh), the figures README.md quotes.
set -euo pipefail
cd "$(dirname "$0")/.."

source scripts/cpu_times.sh
source scripts/test_split.sh

bash scripts/install-deps.sh
# The test driver, the fixture plugins and the benchmark programs' own code at -Og (tests and
# benchmark harness are a third of the compile and little of the run time; the suite only
# smoke-runs a few benchmarks, whose time is spent in libilp): libilp, the CLI and the plugins stay
# Release (-O3), as users build them. See tests/CMakeLists.txt and bench/CMakeLists.txt; measured
# at 89158e9: benchmarks 45 -> 25 CPU s of compile, fixtures 12 -> 5, the smoke runs unchanged.
build_dir="${BUILD_DIR:-build-test}"
BUILD_DIR="$build_dir" bash scripts/build.sh -DILP_WERROR=ON -DILP_UNITY_BUILD=ON -DILP_TESTS_OPTIMIZATION=-Og -DILP_BENCH_OPTIMIZATION=-Og
cpu_phase "build (Release)"
status=0
if [[ "${ILP_SKIP_SANITIZE:-0}" == 1 ]]; then
    (cd "$build_dir" && ctest --output-on-failure -j"$(nproc)" --timeout 600) || status=$?
    cpu_phase "tests (Release, all)"
else
    (cd "$build_dir" && ctest --output-on-failure -j"$(nproc)" --timeout 600 -R "$ilp_release_tests") || status=$?
    cpu_phase "tests (Release share)"
fi
bash scripts/check-install.sh "$(cd "$build_dir" && pwd)"  # install, build examples/ from the prefix, run them
cpu_phase "check-install"
if [[ "${ILP_SKIP_SANITIZE:-0}" != 1 ]]; then
    # The driver's folder first: in `A=x B="${A}" cmd` bash already expands B with A=x.
    BUILD_DIR=build-asan DRIVER_BUILD="$build_dir" bash scripts/sanitize.sh || status=$?
    cpu_phase "sanitizer build + tests"
fi
cpu_report test.sh
exit $status
