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
# Shows the add-on's result lines; on a failure, Blender's last lines and its exit status (a
# filter's status must not stand in for Blender's).
run_blender() {
  local log rc=0
  log=$(blender -b --factory-startup --python-exit-code 1 --python addon/headless.py -- \
    --mesh "$out/genus2.obj" --loops auto "$@" 2>&1) || rc=$?
  grep -E "^(hqd_uv|error)" <<<"$log" || true
  if [ "$rc" -ne 0 ]; then
    tail -n 20 <<<"$log" >&2
    echo "demo: Blender exited with status $rc" >&2
    return "$rc"
  fi
}
run_blender --out "$out/genus2_hqd.blend" --summary "$out/summary.json"
run_blender --out "$out/genus2_hqd.obj" --render "$out/genus2_checker.png" --width 640 --height 480
for f in genus2_hqd.blend summary.json genus2_hqd.obj genus2_checker.png; do
  test -s "$out/$f" || { echo "demo: $out/$f was not written" >&2; exit 1; }
done
echo "wrote $out/genus2_hqd.blend (UV layer HQD, vertex group HQD_zeros), $out/genus2_hqd.obj," \
     "$out/genus2_checker.png and $out/summary.json"
