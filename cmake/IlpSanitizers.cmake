# ILP_SANITIZE=ON builds everything with ASan + UBSan (scripts/sanitize.sh runs the C++ suite
# against such a build).
#
# UBSan's `null` and `alignment` checks are left out: they instrument every load and store, so
# they doubled the compile of the heaviest translation unit (solver, GCC 12, -O1 -g1: 61 s CPU
# with them, 31 s without; ASan alone 23 s) and slow every run. What they would catch is still
# caught: a null dereference faults and ASan reports it with its stack (SEGV on address 0x0), and
# x86-64 tolerates misaligned scalar loads, while the SIMD buffers handed to Embree are allocated
# aligned by construction. Every other check of -fsanitize=undefined stays on (signed overflow,
# shifts, bounds, vptr, object-size, enum and bool loads, returns, unreachable, ...), and any
# report aborts the run.
if(ILP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=null,alignment -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
