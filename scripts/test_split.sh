# Sourced by scripts/test.sh and scripts/sanitize.sh: which tests run against the Release build
# instead of the instrumented (ASan + UBSan) one, as CTest regular expressions over test names.
# scripts/test.sh runs every test once: these against the Release build, all others against the
# instrumented library, CLI and plugins (scripts/sanitize.sh).
#
# Tests that cannot run instrumented:
# - python.pytest, blender.*: an instrumented extension module cannot load into the
#   uninstrumented Python and Blender interpreters.
# - every test whose name mentions OpenCL: PoCL compiles kernels with its bundled LLVM at run
#   time, which under ASan costs minutes per kernel build and reports allocations inside
#   libLLVM/libpocl that we cannot fix. The OpenCL plugin's host code is still built with the
#   sanitizers (ILP_SANITIZE_OPENCL=1 runs these tests there too).
# - export.*: shell scripts that read the Release libilp.so's symbol table (nm, readelf, sed);
#   under the ASan preload LeakSanitizer reports those tools' own leaks.
ilp_uninstrumented_tests='python\.pytest|blender\.|^export\.'
if [[ "${ILP_SANITIZE_OPENCL:-0}" != 1 ]]; then ilp_uninstrumented_tests="$ilp_uninstrumented_tests|opencl"; fi
# Tests at scale: the same solver, refinement and admissibility code as smaller tests that do
# run instrumented, on the real scenes and at the sizes where the results are asserted (exact
# recoveries of 6-10 lights, byte-identical designs across thread counts, every light of every
# method admissible on the shared interiors, the demo brief on its furnished flat). Instrumented
# they cost 4-8x their Release CPU: 290 of the sanitizer pass's 530 CPU s, measured at 240c11e.
ilp_scale_tests='^cli: the demo brief |^shared scenes: every light of every method|^every light of every method is admissible, free|^ground truth on a ceiling mount: |^solver: ground truth, apartment with its 10 lights|^solver: ground truth, other light sets|^solver: same seed gives the same design|^hostile: the same seed gives byte-identical'
ilp_release_tests="$ilp_uninstrumented_tests|$ilp_scale_tests"
