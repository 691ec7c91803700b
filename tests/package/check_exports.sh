#!/usr/bin/env bash
# check_exports.sh LIBRARY PUBLIC_HEADER_DIR: passes when every symbol LIBRARY exports (nm -D
# --defined-only, demangled) is public API, and lists every one that is not.
#
# Public means: a C function named ilp_*, or a name in namespace ilp whose first part after
# "ilp::" is a type or function the public headers declare (Scene, solve, Scene::load, ...), or
# the typeinfo, typeinfo name, vtable or VTT of such a type; never a name inside a detail
# namespace, an anonymous namespace or a type the public headers only forward-declare (a pimpl's
# Impl, CandidateSet::Constraint: their members are internals). The plugin SDK's headers
# (plugin.hpp and the plugin_*.hpp beside it) are compiled into plugins, not libilp, so their
# names do not count.
set -euo pipefail
lib=$1
headers=$2
[[ -f "$lib" ]] || { echo "no such library: $lib" >&2; exit 2; }

# Names the public headers declare at namespace scope: types (class/struct/enum, possibly marked
# ILP_API) and functions (declarations start in column 0, as namespace members do in this tree).
mapfile -t sources < <(ls "$headers"/*.hpp | grep -v -e '/plugin\.hpp$' -e '/plugin_[a-z0-9_]*\.hpp$')
declared=$(
  {
    grep -hoE '^\s*(class|struct|enum( class)?)\s+(ILP_API\s+)?[A-Za-z_][A-Za-z0-9_]*' "${sources[@]}" |
      awk '{print $NF}'
    grep -hE '^[A-Za-z_][A-Za-z0-9_:<>,&* ]*[ &*]\(?[A-Za-z_][A-Za-z0-9_]*\(' "${sources[@]}" |
      grep -vE '^(namespace|using|template|typedef|return|#)' |
      sed -E 's/\(.*//; s/.*[^A-Za-z0-9_]//'
  } | sort -u)
[[ -n "$declared" ]] || { echo "no declarations found in $headers" >&2; exit 2; }
defined=$(grep -hoE '^\s*(class|struct|enum( class)?)\s+(ILP_API\s+)?[A-Za-z_][A-Za-z0-9_]*\s*(final\s*)?[:{]' "${sources[@]}" |
  sed -E 's/\s*(final\s*)?[:{]$//' | awk '{print $NF}' | sort -u)
opaque=$(grep -hoE '^\s*(class|struct)\s+[A-Za-z_][A-Za-z0-9_]*;' "${sources[@]}" | sed -E 's/;$//' |
  awk '{print $NF}' | sort -u | comm -23 - <(echo "$defined"))

total=0
rejected=()
while IFS= read -r sym; do
  [[ -n "$sym" ]] || continue
  total=$((total + 1))
  if [[ "$sym" =~ ^ilp_[A-Za-z0-9_]+$ ]]; then continue; fi
  name=$sym
  for prefix in "typeinfo name for " "typeinfo for " "vtable for " "VTT for " \
                "non-virtual thunk to " "virtual thunk to "; do
    name=${name#"$prefix"}
  done
  ok=false
  if [[ "$name" == ilp::* && "$name" != *"::detail::"* && "$name" != *"(anonymous namespace)"* ]]; then
    first=${name#ilp::}
    first=${first%%[:(<[ ]*}
    if grep -qxF -- "$first" <<<"$declared"; then ok=true; fi
    # The qualified name's parts (before the parameter list): none may be an opaque type.
    scope=${name%%(*}
    read -ra parts <<<"${scope//::/ }"  # read, not an unquoted expansion: no globbing of operator*
    for part in "${parts[@]}"; do
      if grep -qxF -- "$part" <<<"$opaque"; then ok=false; fi
    done
  fi
  $ok || rejected+=("$sym")
done < <(nm -D --defined-only -C "$lib" | cut -d' ' -f3-)

if [[ ${#rejected[@]} -gt 0 ]]; then
  printf 'not public API: %s\n' "${rejected[@]}"
  echo "$lib: ${#rejected[@]} of $total exported symbols are not public API"
  exit 1
fi
[[ $total -gt 0 ]] || { echo "$lib exports nothing" >&2; exit 1; }
echo "$lib: all $total exported symbols are public API"
