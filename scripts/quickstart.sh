#!/usr/bin/env bash
# Quick start, command 1: install dependencies, build, and run the main job on the bundled demo
# apartment. Results land in out/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
mkdir -p out/demo
./build/bin/ilp contributions --scene demo/apartment.obj --goal demo/apartment-goal.json
