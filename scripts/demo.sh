#!/usr/bin/env bash
# Sets up, builds and runs the main job on a built-in example: a procedural genus-2 surface,
# its two handle loops found automatically, the three-step diffusion, and a summary.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build --target hqd_cli
mkdir -p build/demo
./build/bin/hqd generate --genus 2 --resolution 16 --out build/demo/genus2.obj
./build/bin/hqd loops build/demo/genus2.obj --mode handles --out build/demo/loops.json
./build/bin/hqd foliate build/demo/genus2.obj --loops build/demo/loops.json \
  --report build/demo/report.json --foliation-out build/demo/foliation.json
echo "report: build/demo/report.json (zeros with positions, timings); foliation: build/demo/foliation.json"
