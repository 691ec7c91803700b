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
# - the thread pool's failed-start test: it limits a forked child's address space (RLIMIT_AS),
#   under which the preloaded ASan runtime cannot map its shadow and fake stacks.
ilp_uninstrumented_tests='python\.pytest|blender\.|^export\.|^plugin sdk: a pool whose threads cannot all start'
if [[ "${ILP_SANITIZE_OPENCL:-0}" != 1 ]]; then ilp_uninstrumented_tests="$ilp_uninstrumented_tests|opencl"; fi
# Tests at scale: the same solver, refinement, admissibility, luminaire and path-tracing code as
# smaller tests that do run instrumented, on the real scenes and at the sizes where the results
# are asserted (exact recoveries of 6-10 lights, byte-identical designs across thread counts,
# every light of every method admissible on the shared interiors, the demo brief on its
# furnished flat). Instrumented they cost 4-8x their Release CPU: 290 of the sanitizer pass's
# 530 CPU s, measured at 240c11e.
ilp_scale_tests='^cli: the demo brief |^shared scenes: every light of every method|^every light of every method is admissible, free|^ground truth on a ceiling mount: |^solver: ground truth, apartment with its 10 lights|^solver: ground truth, other light sets|^solver: same seed gives the same design|^hostile: the same seed gives byte-identical'
# Path-traced and luminaire solves at scale, and the benchmark harness: measured one at a time
# (scripts/test_costs.py, at 4722936, on a loaded machine) they were 144 of the sanitizer pass's
# 340 CPU s; against Release they cost 19. What each repeats runs instrumented in a smaller test:
# - the GI stage through the CLI (41 s) and annealing on path-traced columns (16 s): the GI
#   stage's closed-box test, the requirements brief re-solved with interreflection through the
#   CLI, the solver's annealing tests on direct light, the path tracer's furnace, light-path and
#   seed tests;
# - rooms behind thin partitions against Cycles (9 s): the same path tracer on the furnace;
# - the luminaire ground truths on the apartment (17 and 11 s) and the free-aim solve through
#   the CLI (11 s): the luminaire solver's one-type pipeline, rating, spacing, tilted-spot and
#   wall tests, and the luminaire brief through the CLI;
# - the benchmark smoke runs (table 26 s, luminaire row 7 s, requirement rows 8 s): bench/'s
#   harness code is not the library's; the methods it runs have their own instrumented tests;
# - the requirements route chosen through the CLI (20 s instrumented, at 1484015): the coverage
#   route and the choice between routes run instrumented in tests/unit/test_requirements_solve.cpp.
# - the session's quality tests (a warm re-solve against cold solves of the edited goal, moved
#   sensors; 28 s against Release, seven and four solves of the demo): the session's warm path,
#   its matrix reuse and its cache files run instrumented in its save/load test and in the CLI's
#   --cache test, at a smaller size.
ilp_scale_tests="$ilp_scale_tests"'|^session: a one-region edit re-solved warm|^session: moved sensors recompute the matrix|^cli: solve adds the GI stage where|^cli: annealing improves cuts on path-traced|^pathtrace: rooms behind thin partitions|^luminaire solver: apartment ground truth of|^luminaire solver: ground truth of two fixture types|^cli: a luminaire aimed "free" is aimed within|^baselines: benchmark smoke run|^baselines: benchmark luminaire row|^baselines: bench_table.s requirement rows|^cli: --positions picks the LP search.s route'
ilp_release_tests="$ilp_uninstrumented_tests|$ilp_scale_tests"
