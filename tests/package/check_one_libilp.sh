#!/usr/bin/env bash
# check_one_libilp.sh TESTS TESTS_INTERNAL CLI PLUGIN_DIR: one copy of libilp per process. The
# public test driver and the CLI load libilp.so; the internal test driver carries the library's
# objects itself and must not load libilp.so as well (two plugin registries, two copies of every
# static); no in-tree plugin may load libilp.so (the plugin SDK is headers only), so a plugin
# adds no second copy to either driver.
set -uo pipefail
needs_libilp() { readelf -d "$1" | grep -q 'NEEDED.*\[libilp\.so'; }
fail=0
for f in "$1" "$3"; do
  if needs_libilp "$f"; then echo "ok: $(basename "$f") loads libilp.so"; else echo "FAIL: $f does not load libilp.so"; fail=1; fi
done
if needs_libilp "$2"; then echo "FAIL: $2 links the objects and loads libilp.so too"; fail=1; else echo "ok: $(basename "$2") carries the objects, no libilp.so"; fi
n=0
for p in "$4"/*.so; do
  [[ -e "$p" ]] || continue
  n=$((n + 1))
  if needs_libilp "$p"; then echo "FAIL: plugin $p loads libilp.so"; fail=1; fi
done
[[ $n -gt 0 ]] || { echo "FAIL: no plugins in $4"; fail=1; }
[[ $fail == 0 ]] && echo "ok: none of the $n plugins loads libilp.so"
exit $fail
