#!/usr/bin/env bash
# The README demo, end to end on a procedural genus-2 surface: it must report no poles and
# zeros of total index -4.
set -eu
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
echo "2 passed, 0 failed"
