# ILP_SANITIZE=ON builds everything with ASan + UBSan (scripts/sanitize.sh runs the C++ suite
# against such a build).
#
# UBSan's `null` and `alignment` checks are left out: they instrument every load and store, so
# they doubled the compile of the heaviest translation unit (solver, GCC 12, -O1 -g1: 61 s CPU
# with them, 31 s without; ASan alone 23 s) and slow every run. What they would catch is still
# caught: a null dereference faults and ASan reports it with its stack (SEGV on address 0x0), and
# x86-64 tolerates misaligned scalar loads, while the SIMD buffers handed to Embree are allocated
# aligned by construction. `vptr` (the dynamic-type check of every member access and downcast of
# a polymorphic object) is left out too: it was 12 of the 52 CPU s of the heaviest translation
# unit (output, -O1 -g1), and this code has few polymorphic types (the estimator interface, its
# adapters), whose use after destruction ASan reports anyway. ASan's use-after-scope
# instrumentation (poisoning every local whose address is taken at the end of its scope) is off:
# it was 17 of the 40 CPU s of the output unit and 6 of the 35 of the solver's (-O1 -g1), and
# the commonest case it catches, a pointer to a block's local used after the block, is a compile
# error here already (GCC 12's -Wdangling-pointer=2 is part of -Wall, and -Werror is on).
# Use after free and after return (detect_stack_use_after_return, scripts/sanitize.sh) stay
# checked. Every other check of
# -fsanitize=undefined stays on (signed overflow, shifts, bounds, object-size, enum and bool
# loads, returns, unreachable, ...), and any report aborts the run.
if(ILP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize=null,alignment,vptr
                      -fno-sanitize-address-use-after-scope -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
