#!/usr/bin/env bash
# Quick start, command 2 (and CI): install dependencies, build with warnings as errors, run
# every test, check the installed SDK, then run the whole suite again under AddressSanitizer +
# UndefinedBehaviorSanitizer (scripts/sanitize.sh; ILP_SKIP_SANITIZE=1 skips that part locally).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
BUILD_DIR=${BUILD_DIR:-build-test} bash scripts/build.sh -DILP_WERROR=ON
cd "${BUILD_DIR:-build-test}"
ctest --output-on-failure -j"$(nproc)" --timeout 600
bash "$OLDPWD/scripts/check-install.sh" "$PWD"  # install, build examples/ from the prefix, run them
cd "$OLDPWD"
if [[ "${ILP_SKIP_SANITIZE:-0}" != 1 ]]; then
    bash scripts/sanitize.sh
fi
