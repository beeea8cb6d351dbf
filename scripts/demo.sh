#!/usr/bin/env bash
# Sets up, builds and runs the main job on a built-in example, the way an artist or a pipeline
# would: headless Blender with the HQD UV add-on on a procedural genus-2 surface, automatic
# handle loops, the harmonic foliation and its natural coordinates written as a UV layer and a
# zeros vertex group, saved as .blend and .obj, plus a checker render of the new UVs.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build
out=build/demo
mkdir -p "$out"
./build/bin/hqd generate --genus 2 --resolution 12 --out "$out/genus2.obj"
run_blender() {
  blender -b --factory-startup --python-exit-code 1 --python addon/headless.py -- \
    --mesh "$out/genus2.obj" --loops auto "$@" 2>&1 |
    grep -E "^(hqd_uv|error)" || true
  test "${PIPESTATUS[0]}" -eq 0
}
run_blender --out "$out/genus2_hqd.blend" --summary "$out/summary.json"
run_blender --out "$out/genus2_hqd.obj" --render "$out/genus2_checker.png" --width 640 --height 480
echo "wrote $out/genus2_hqd.blend (UV layer HQD, vertex group HQD_zeros), $out/genus2_hqd.obj," \
     "$out/genus2_checker.png and $out/summary.json"
