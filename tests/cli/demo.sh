#!/usr/bin/env bash
# The README demo, end to end on a procedural genus-2 surface: it must report no poles and
# zeros of total index -4.  pipefail: a failing hqd ahead of tee fails the test.
set -euo pipefail
hqd=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$hqd" generate --genus 2 --resolution 12 --out "$tmp/g2.obj"
"$hqd" loops "$tmp/g2.obj" --count 2 --out "$tmp/loops.json"
"$hqd" foliate "$tmp/g2.obj" --loops "$tmp/loops.json" --report "$tmp/report.json" --quiet | tee "$tmp/summary.txt"
grep -q ", 0 poles, index sum -4," "$tmp/summary.txt"
grep -q '"converged": true' "$tmp/report.json"
# Automatic handle loops, no loops file.
"$hqd" foliate "$tmp/g2.obj" --loops auto:handles --quiet | tee "$tmp/auto.txt"
grep -q ", 2 loops, .* 0 poles, index sum -4," "$tmp/auto.txt"
# Natural coordinates on a torus: an OBJ with per-corner vt and a seamless map.
"$hqd" generate --genus 1 --resolution 12 --out "$tmp/torus.obj" >/dev/null
"$hqd" param "$tmp/torus.obj" --loops auto --out "$tmp/torus_uv.obj" --report "$tmp/torus.json" --uv-svg "$tmp/torus.svg" --quiet
[ "$(grep -c '^f ' "$tmp/torus_uv.obj")" -eq "$(grep -c '^f ' "$tmp/torus.obj")" ]
grep -q '^vt ' "$tmp/torus_uv.obj"
grep -q '"flipped_faces": 0' "$tmp/torus.json"
grep -q '<svg' "$tmp/torus.svg"
echo "demo: every check passed"
