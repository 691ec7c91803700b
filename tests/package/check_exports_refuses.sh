#!/usr/bin/env bash
# check_exports_refuses.sh FIXTURE PUBLIC_HEADER_DIR CHECK: proves that check_exports.sh can
# fail. FIXTURE (fixtures/export_planted.cpp, default visibility) exports one public function,
# the typeinfo of the public ilp::Error, and planted non-API symbols; CHECK must exit 1 and name
# each planted one, and must not name the public ones.
set -uo pipefail
out=$(bash "$3" "$1" "$2")
rc=$?
echo "$out"
[[ $rc == 1 ]] || { echo "FAIL: the check exited $rc on the planted library, want 1"; exit 1; }
fail=0
for planted in 'ilp::solver::planted_internal(int)' 'ilp::detail::planted_detail()' \
               'planted_global_function()' 'ilp::AdmissibleSpace::Impl::planted_impl() const' \
               'ilp::planted_pointer' 'ilp::PlantedType::value() const'; do
  grep -qxF "not public API: $planted" <<<"$out" || { echo "FAIL: not refused: $planted"; fail=1; }
done
grep -q '^not public API: .*std::vector<int' <<<"$out" || { echo "FAIL: no std::vector<int> instantiation refused"; fail=1; }
exported=$(nm -D --defined-only -C "$1")
for public in 'ilp::goal_area(ilp::Scene const&, ilp::Goal const&)' 'typeinfo for ilp::Error'; do
  grep -qF "not public API: $public" <<<"$out" && { echo "FAIL: a public symbol was refused: $public"; fail=1; }
  grep -qF "$public" <<<"$exported" || { echo "FAIL: the fixture does not export $public"; fail=1; }
done
[[ $fail == 0 ]] && echo "ok: every planted export refused, the public ones kept"
exit $fail
