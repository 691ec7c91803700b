#!/usr/bin/env bash
# Proves that an installed libilp is usable on its own: installs into a temporary prefix, moves
# the prefix (relocatability), builds examples/ from a copy outside the source tree against the
# prefix only, and runs the installed `ilp` with the out-of-tree plugin.
#
#   scripts/check-install.sh [BUILD_DIR]   # reuse (and bring up to date) an existing build
#
# Exits non-zero on the first failure; KEEP=1 keeps the temporary folder for inspection.
set -euo pipefail

src=$(cd "$(dirname "$0")/.." && pwd)
jobs=$(nproc 2>/dev/null || echo 2)
work=$(mktemp -d "${TMPDIR:-/tmp}/ilp-check-install.XXXXXX")
if [[ "${KEEP:-0}" == 1 ]]; then
  trap 'echo "kept: $work"' EXIT
else
  trap 'rm -rf "$work"' EXIT
fi
log="$work/log"
mkdir -p "$log"

step() { printf '\n== %s  (%ds)\n' "$*" "$SECONDS"; }
pass() { printf 'ok: %s\n' "$*"; }
fail() { printf 'FAIL: %s\n' "$*" >&2; exit 1; }
# run NAME CMD...: runs quietly, shows the log when it fails.
run() {
  local name=$1; shift
  if ! "$@" >"$log/$name.log" 2>&1; then
    cat "$log/$name.log" >&2
    fail "$name: $*"
  fi
}

step "build"
if [[ $# -ge 1 ]]; then
  build=$(cd "$1" && pwd)
else
  build="$work/build"
  run configure cmake -S "$src" -B "$build" -DCMAKE_BUILD_TYPE=Release \
    -DILP_BUILD_TESTS=OFF -DILP_BUILD_BENCH=OFF
fi
run build cmake --build "$build" -j"$jobs"
pass "built in $build"

step "install into a temporary prefix, then move it"
run install cmake --install "$build" --prefix "$work/staging"
mv "$work/staging" "$work/prefix"
prefix="$work/prefix"
libdir=""
for d in lib lib64 "lib/$(gcc -print-multiarch 2>/dev/null || true)"; do
  if [[ -e "$prefix/$d/libilp.so" ]]; then libdir=$d; break; fi
done
[[ -n "$libdir" ]] || fail "no libilp.so under $prefix"
for f in bin/ilp "$libdir/libilp.so" include/ilp/ilp.hpp include/ilp/plugin.hpp \
         include/ilp/plugin_abi.h include/ilp/plugin_descriptors.hpp include/ilp/plugin_failure.hpp \
         include/ilp/plugin_thread_pool.hpp include/ilp/plugin_emission.hpp include/ilp/splitmix64.hpp \
         include/ilp/conformance.hpp include/ilp/export.hpp \
         include/ilp/version.hpp \
         "$libdir/cmake/ilp/ilpConfig.cmake" "$libdir/cmake/ilp/ilpConfigVersion.cmake" \
         "$libdir/cmake/ilp/ilpTargets.cmake" "$libdir/cmake/ilp/IlpPlugin.cmake" \
         "$libdir/pkgconfig/ilp.pc"; do
  [[ -e "$prefix/$f" ]] || fail "not installed: $f"
done
soname=$(readelf -d "$prefix/$libdir/libilp.so" | sed -n 's/.*(SONAME).*\[\(.*\)\]/\1/p')
[[ -n "$soname" && -e "$prefix/$libdir/$soname" ]] || fail "libilp.so has no soname file ($soname)"
pass "layout: $libdir/libilp.so -> $soname, headers, CMake package, ilp.pc"
# The generated headers: the version is project()'s, the same the CLI prints below.
grep -q "^#define ILP_VERSION_STRING \"[0-9][0-9.]*\"" "$prefix/include/ilp/version.hpp" \
  || fail "include/ilp/version.hpp has no generated ILP_VERSION_STRING"
grep -q "define ILP_API __attribute__((visibility(\"default\")))" "$prefix/include/ilp/export.hpp" \
  || fail "include/ilp/export.hpp does not define ILP_API as an export"
run exports bash "$src/tests/package/check_exports.sh" "$prefix/$libdir/$soname" "$prefix/include/ilp"
pass "generated ilp/version.hpp and ilp/export.hpp installed; $(tail -1 "$log/exports.log" | sed 's#.*: ##')"
plugins=("$prefix/$libdir/ilp/plugins/"*.so)
[[ -e "${plugins[0]}" ]] || fail "no plugins installed in $libdir/ilp/plugins"
pass "plugins installed: $(cd "$prefix/$libdir/ilp/plugins" && echo *.so)"

runpath=$(readelf -d "$prefix/bin/ilp" | sed -n 's/.*(RUNPATH).*\[\(.*\)\]/\1/p')
[[ "$runpath" == '$ORIGIN/../'"$libdir" ]] || fail "bin/ilp RUNPATH is '$runpath', want \$ORIGIN/../$libdir"
for f in "$prefix/bin/ilp" "$prefix/$libdir/libilp.so" "${plugins[@]}"; do
  if readelf -d "$f" | grep -E 'R(UN)?PATH' | grep -qF "$build"; then
    fail "$f keeps an RPATH into the build tree"
  fi
done
pass "bin/ilp RUNPATH \$ORIGIN/../$libdir, nothing points into the build tree"

# The exported interface must carry only Threads: Embree, OpenMesh, Eigen, PNG, nlohmann are
# private to libilp.so.
if grep INTERFACE_ "$prefix/$libdir/cmake/ilp/ilpTargets.cmake" | grep -Eiq 'embree|openmesh|eigen|png|nlohmann|boost'; then
  grep INTERFACE_ "$prefix/$libdir/cmake/ilp/ilpTargets.cmake" >&2
  fail "a private dependency leaks into the exported interface"
fi
pass "exported interface: no Embree/OpenMesh/Eigen/PNG/nlohmann/Boost"

ilp="$prefix/bin/ilp"
run version env -u LD_LIBRARY_PATH "$ilp" --version
pass "installed ilp runs from the moved prefix: $(cat "$log/version.log")"

step "the Python module from the moved prefix"
pydirs=("$prefix"/lib*/python3*/site-packages "$prefix"/lib/*/python3*/site-packages)
pydir=""
for d in "${pydirs[@]}"; do
  if [[ -e "$d/ilp/__init__.py" ]]; then pydir=$d; break; fi
done
if [[ -z "$pydir" ]]; then
  if grep -q '^ILP_BUILD_PYTHON:BOOL=ON' "$build/CMakeCache.txt"; then
    fail "ILP_BUILD_PYTHON is on but no ilp package is installed under $prefix"
  fi
  echo "skipped: the build has no Python module (ILP_BUILD_PYTHON off: Python 3 or pybind11 missing)"
else
  pyexe=$(sed -n 's/^Python3_EXECUTABLE:[A-Z]*=//p' "$build/CMakeCache.txt")
  pyexe=${pyexe:-python3}
  for f in "$pydir"/ilp/_core*.so; do
    if readelf -d "$f" | grep -E 'R(UN)?PATH' | grep -qF "$build"; then
      fail "$f keeps an RPATH into the build tree"
    fi
  done
  run py-import env -u LD_LIBRARY_PATH -u ILP_PLUGIN_PATH PYTHONPATH="$pydir" "$pyexe" -c \
    "import ilp; print(ilp.__version__); print(' '.join(e['name'] for e in ilp.estimators() if e['usable']))"
  grep -qF "$(head -1 "$log/py-import.log")" "$log/version.log" \
    || { cat "$log/py-import.log" "$log/version.log" >&2; fail "ilp.__version__ differs from ilp --version"; }
  grep -qw direct <(sed -n 2p "$log/py-import.log") || { cat "$log/py-import.log" >&2; fail "the installed ilp module finds no direct estimator"; }
  pass "import ilp from $pydir: version $(head -1 "$log/py-import.log"), estimators $(sed -n 2p "$log/py-import.log")"
  # A copy outside the source tree, laid out as the example expects (../../demo beside it).
  mkdir -p "$work/py/examples" "$work/py/demo"
  cp -r "$src/examples/python" "$work/py/examples/"
  cp "$src/demo/apartment.obj" "$src/demo/apartment.mtl" "$src/demo/apartment-goal.json" "$work/py/demo/"
  run py-demo env -u LD_LIBRARY_PATH -u ILP_PLUGIN_PATH PYTHONPATH="$pydir" "$pyexe" \
    "$work/py/examples/python/solve_demo.py" --quick
  grep -Eq '^[0-9]+ lights, error' <(tr '\r' '\n' <"$log/py-demo.log") || { cat "$log/py-demo.log" >&2; fail "solve_demo.py printed no design"; }
  pass "examples/python/solve_demo.py --quick with the installed module: $(tr '\r' '\n' <"$log/py-demo.log" | grep -E '^[0-9]+ lights, error')"
fi

step "a pkg-config consumer, built outside the source tree"
mkdir -p "$work/probe"
cat >"$work/probe/probe.cpp" <<'EOF'
// Prints what the installed libilp's loader sees: its default plugin folder and every record.
#include <cstdio>
#include <ilp/ilp.hpp>
int main() {
    std::printf("folder %s\n", ilp::PluginRegistry::default_plugin_folder().c_str());
    ilp::PluginRegistry registry;
    for (const auto& r : registry.records())
        if (r.usable)
            std::printf("usable %s %s\n", r.info.name.c_str(), r.path.c_str());
        else
            std::printf("refused %s: %s\n", r.path.c_str(), r.reason.c_str());
    return 0;
}
EOF
export PKG_CONFIG_PATH="$prefix/$libdir/pkgconfig"
# shellcheck disable=SC2046
run probe-build c++ -std=c++17 -o "$work/probe/probe" "$work/probe/probe.cpp" \
  $(pkg-config --cflags --libs ilp) -Wl,-rpath,"$(pkg-config --variable=libdir ilp)"
run probe env -u ILP_PLUGIN_PATH "$work/probe/probe"
folder=$(sed -n 's/^folder //p' "$log/probe.log")
[[ "$(cd "$folder" && pwd -P)" == "$(cd "$prefix/$libdir/ilp/plugins" && pwd -P)" ]] \
  || fail "the installed libilp looks for plugins in '$folder', not beside itself"
[[ "$(cd "$(pkg-config --variable=plugindir ilp)" && pwd -P)" == "$(cd "$folder" && pwd -P)" ]] \
  || fail "ilp.pc plugindir disagrees with the loader"
grep -q '^refused' "$log/probe.log" && { cat "$log/probe.log" >&2; fail "an installed plugin is refused"; }
mapfile -t installed < <(sed -n 's/^usable \([^ ]*\) .*/\1/p' "$log/probe.log")
[[ ${#installed[@]} -gt 0 ]] || fail "the installed libilp finds no plugins"
pass "relocated libilp finds its plugins beside itself: ${installed[*]}"

step "examples built from a copy of examples/ against the prefix"
cp -r "$src/examples" "$work/examples"
for ex in host_app estimator_custom; do
  run "$ex-configure" cmake -S "$work/examples/$ex" -B "$work/examples/$ex/build" \
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" -DCMAKE_EXPORT_COMPILE_COMMANDS=ON \
    -DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON -DCMAKE_INSTALL_PREFIX="$work/custom-prefix"
  run "$ex-build" cmake --build "$work/examples/$ex/build" -j"$jobs"
  if grep -qF "$src/" "$work/examples/$ex/build/compile_commands.json"; then
    fail "$ex compiles with paths into the source tree"
  fi
done
custom_dir="$work/examples/estimator_custom/build/plugins"
[[ -e "$custom_dir/estimator_unshadowed.so" ]] || fail "the custom plugin is not in build/plugins"
exported=$(nm -D --defined-only "$custom_dir/estimator_unshadowed.so" | awk '{print $3}')
[[ "$exported" == ilp_plugin_entry ]] || fail "the custom plugin exports more than ilp_plugin_entry: $exported"
run custom-install cmake --install "$work/examples/estimator_custom/build"
[[ -e "$work/custom-prefix/lib/ilp/plugins/estimator_unshadowed.so" ]] \
  || fail "the custom plugin does not install into <prefix>/lib/ilp/plugins"
pass "host_app and estimator_unshadowed built from the prefix alone; the plugin exports ilp_plugin_entry only"

step "host_app on the demo apartment"
scene="$src/demo/apartment.obj" goal="$src/demo/apartment-goal.json"
[[ -e "$scene" && -e "$goal" ]] || fail "demo scene or goal missing ($scene, $goal)"
run host_app env -u ILP_PLUGIN_PATH "$work/examples/host_app/build/host_app" "$scene" "$goal" 150 1500
grep -Eq '^[0-9]+ lights, relative error' "$log/host_app.log" || { cat "$log/host_app.log" >&2; fail "host_app printed no design"; }
pass "host_app: $(grep -E '^[0-9]+ lights' "$log/host_app.log")"

step "the installed ilp with the custom plugin"
export ILP_PLUGIN_PATH="$custom_dir"
run estimators "$ilp" estimators
grep -q unshadowed "$log/estimators.log" || { cat "$log/estimators.log" >&2; fail "ilp estimators does not list unshadowed"; }
pass "ilp estimators lists unshadowed"
run solve "$ilp" solve --scene "$scene" --goal "$goal" --sensors 150 --candidates 1500 \
  --estimator unshadowed --out "$work/design-unshadowed.json"
[[ -s "$work/design-unshadowed.json" ]] || fail "ilp solve wrote no design"
grep -q unshadowed "$work/design-unshadowed.json" || fail "the design does not name the unshadowed estimator"
pass "ilp solve --estimator unshadowed: $(grep -Em1 '^[0-9]+ lights' "$log/solve.log" || echo 'design written')"

step "conformance of every installed plugin and the custom one"
for name in "${installed[@]}" unshadowed; do
  if "$ilp" check-estimator "$name" >"$log/check-$name.log" 2>&1; then
    pass "check-estimator $name: $(grep '^shadows:' "$log/check-$name.log" || true)"
  else
    cat "$log/check-$name.log" >&2
    fail "check-estimator $name"
  fi
done
unset ILP_PLUGIN_PATH

step "a plugin built for another ABI is refused with its reason"
mkdir -p "$work/abi99"
cat >"$work/abi99/abi99.cpp" <<'EOF'
// A table as a future SDK might write it: the loader must read abi_version and stop there.
#include <ilp/plugin_abi.h>
static const ilp_plugin_table table = {sizeof(ilp_plugin_table), 99u, "abi99", "0.0.0",
                                       "built against plugin ABI 99", 0,
                                       nullptr, nullptr, nullptr, nullptr, nullptr, nullptr};
extern "C" ILP_PLUGIN_EXPORT const ilp_plugin_table* ilp_plugin_entry(uint32_t) { return &table; }
EOF
run abi99-build c++ -std=c++17 -shared -fPIC -fvisibility=hidden $(pkg-config --cflags ilp) \
  -o "$work/abi99/abi99.so" "$work/abi99/abi99.cpp"
ILP_PLUGIN_PATH="$work/abi99" run abi99-probe "$work/probe/probe"
grep -q "refused $work/abi99/abi99.so: .*99" "$log/abi99-probe.log" \
  || { cat "$log/abi99-probe.log" >&2; fail "the loader did not refuse the ABI 99 plugin with a reason"; }
pass "loader: $(grep abi99.so "$log/abi99-probe.log")"
ILP_PLUGIN_PATH="$work/abi99" run abi99-estimators "$ilp" estimators
grep -q "99" "$log/abi99-estimators.log" \
  || { cat "$log/abi99-estimators.log" >&2; fail "ilp estimators does not show why abi99.so was refused"; }
set +e
"$ilp" check-estimator abi99 --plugin-path "$work/abi99" >"$log/abi99-check.log" 2>&1
rc=$?
set -e
[[ $rc == 1 ]] && grep -q "99" "$log/abi99-check.log" \
  || { cat "$log/abi99-check.log" >&2; fail "check-estimator abi99 should fail cleanly (exit 1, reason), got exit $rc"; }
pass "ilp estimators and ilp check-estimator report the refusal (exit $rc)"

# The other direction: a plugin built with the installed SDK declines a host of another ABI.
cat >"$work/abi99/ask.cpp" <<'EOF'
// Asks a plugin's entry for ABI versions 0, this one and this one + 1; prints what it returned.
#include <dlfcn.h>
#include <cstdio>
#include <ilp/plugin_abi.h>
int main(int, char** argv) {
    void* h = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
    if (!h) return 2;
    void* sym = dlsym(h, ILP_PLUGIN_ENTRY_SYMBOL);
    if (!sym) return 2;
    auto entry = reinterpret_cast<ilp_plugin_entry_fn>(sym);
    const uint32_t versions[3] = {0u, ILP_PLUGIN_ABI_VERSION, ILP_PLUGIN_ABI_VERSION + 1};
    for (uint32_t v : versions) std::printf("%u:%s ", v, entry(v) ? "table" : "declined");
    std::printf("\n");
    return 0;
}
EOF
run abi-ask-build c++ -std=c++17 $(pkg-config --cflags ilp) -o "$work/abi99/ask" "$work/abi99/ask.cpp"
run abi-ask "$work/abi99/ask" "$custom_dir/estimator_unshadowed.so"
abi=$(sed -n 's/^#define ILP_PLUGIN_ABI_VERSION \([0-9]*\)u$/\1/p' "$prefix/include/ilp/plugin_abi.h")
[[ -n "$abi" ]] || fail "no ILP_PLUGIN_ABI_VERSION in the installed plugin_abi.h"
grep -qx "0:declined $abi:table $((abi + 1)):declined " "$log/abi-ask.log" \
  || { cat "$log/abi-ask.log" >&2; fail "the SDK plugin's entry does not serve exactly its own ABI version"; }
pass "estimator_unshadowed (built with the installed SDK) serves ABI $abi, declines 0 and $((abi + 1))"

printf '\ncheck-install: all checks passed in %ds\n' "$SECONDS"
