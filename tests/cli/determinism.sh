#!/usr/bin/env bash
# The automatic loops are the same run after run: separate processes (so a dependence on
# addresses, hashing or thread timing would show) give byte-identical loops files, in every
# mode, on a procedural genus-3 surface and on the shared meshes named below when present.
# usage: determinism.sh HQD_BINARY SHARED_MESH_DIR
set -uo pipefail
hqd=$1
shared=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
pass=0
"$hqd" generate --genus 3 --resolution 12 --out "$tmp/g3.obj" >/dev/null || { echo "generate failed" >&2; exit 1; }
meshes=("$tmp/g3.obj")
for m in genus3_7k.off fertility_4k.off sculpt_6k.off; do
  [ -f "$shared/$m" ] && meshes+=("$shared/$m")
done
for mesh in "${meshes[@]}"; do
  for mode in handles tunnels pants; do
    name="$(basename "$mesh") $mode"
    if "$hqd" loops "$mesh" --mode "$mode" --out "$tmp/a.json" 2>"$tmp/err" &&
       "$hqd" loops "$mesh" --mode "$mode" --out "$tmp/b.json" 2>>"$tmp/err" &&
       [ -s "$tmp/a.json" ] && cmp -s "$tmp/a.json" "$tmp/b.json"; then
      pass=$((pass + 1))
    else
      echo "FAIL $name: the two runs differ or failed:" >&2
      cat "$tmp/err" >&2
      fail=$((fail + 1))
    fi
  done
done
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
