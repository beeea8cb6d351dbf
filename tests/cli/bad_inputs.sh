#!/usr/bin/env bash
# Every bad input exits with status 2 and one line "error: ..." naming the problem.
# usage: bad_inputs.sh HQD_BINARY SHARED_MESH_DIR
set -u
hqd=$1
shared=$2
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
pass=0

# expect NAME PATTERN -- command...: exit 2 (EXPECT_RC=N: N), exactly one stderr line, starting
# "error:" and matching PATTERN.
expect() {
  local name=$1 pattern=$2
  shift 3
  "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  local lines
  lines=$(wc -l <"$tmp/err")
  if [ "$rc" -eq "${EXPECT_RC:-2}" ] && [ "$lines" -eq 1 ] && grep -q "^error: .*$pattern" "$tmp/err"; then
    pass=$((pass + 1))
  else
    echo "FAIL $name: exit $rc, stderr:" >&2
    cat "$tmp/err" >&2
    fail=$((fail + 1))
  fi
}

"$hqd" generate --genus 1 --resolution 8 --out "$tmp/torus.obj" >/dev/null || { echo "generate failed" >&2; exit 1; }
"$hqd" generate --genus 2 --resolution 8 --out "$tmp/g2.obj" >/dev/null || { echo "generate failed" >&2; exit 1; }
"$hqd" loops "$tmp/g2.obj" --count 1 --out "$tmp/g2_loops.json" || { echo "loops failed" >&2; exit 1; }

# A closed genus-0 mesh (octahedron), an open one (octahedron less a face), a non-manifold edge.
cat >"$tmp/octa.obj" <<'OBJ'
v 1 0 0
v -1 0 0
v 0 1 0
v 0 -1 0
v 0 0 1
v 0 0 -1
f 1 3 5
f 3 2 5
f 2 4 5
f 4 1 5
f 3 1 6
f 2 3 6
f 4 2 6
f 1 4 6
OBJ
head -n 13 "$tmp/octa.obj" >"$tmp/open.obj"
{ cat "$tmp/octa.obj"; echo "v 2 2 2"; echo "f 1 3 7"; } >"$tmp/nonmanifold.obj"
printf 'OFF\n4 2 0\n0 0 0\n1 0 0\n' >"$tmp/truncated.off"
printf 'this is not a mesh\n' >"$tmp/garbage.obj"
echo '{"loops": [{"vertices": [0, 1, 2], "weight": 1.0}' >"$tmp/malformed.json"
echo '{"loops": [{"vertices": [0, 1, 2]}]}' >"$tmp/tri.json"
echo '{"loops": []}' >"$tmp/empty.json"
echo '{"loops": [{"vertices": [0, 1, 2], "weight": -1}]}' >"$tmp/negative.json"
"$hqd" loops "$tmp/g2.obj" --mode handles | sed 's/"weight":1.0}\]}$/"weight":1e-7}]}/' >"$tmp/light.json"
# Two copies of the same loop (printed on one line when --out is not given): they cross.
"$hqd" loops "$tmp/g2.obj" --count 1 | sed 's/^{"loops":\[\(.*\)\]}$/{"loops":[\1,\1]}/' >"$tmp/twice.json"

# A valid torus loop, the same with its second vertex dropped (a gap), and two torus loops.
"$hqd" loops "$tmp/torus.obj" --count 1 >"$tmp/torus_loop.json"
sed 's/"vertices":\[\([0-9]*\),[0-9]*,/"vertices":[\1,/' "$tmp/torus_loop.json" >"$tmp/gap.json"
sed 's/^{"loops":\[\(.*\)\]}$/{"loops":[\1,\1]}/' "$tmp/torus_loop.json" >"$tmp/torus_two.json"

expect gap "not joined by a mesh edge" -- "$hqd" foliate "$tmp/torus.obj" --loops "$tmp/gap.json"
expect genus1_two_loops "exactly 1 loop" -- "$hqd" foliate "$tmp/torus.obj" --loops "$tmp/torus_two.json"
expect param_no_out "param needs --out" -- "$hqd" param "$tmp/torus.obj" --loops "$tmp/torus_loop.json"
expect param_bad_solver "fast or whitehead" -- "$hqd" param "$tmp/torus.obj" --loops "$tmp/torus_loop.json" --solver best --out "$tmp/x.obj"
expect param_bad_triangulation "intrinsic or clamp" -- "$hqd" foliate "$tmp/torus.obj" --loops "$tmp/torus_loop.json" --triangulation flat
expect bad_coarse_to_fine "auto, subdivision or off" -- "$hqd" foliate "$tmp/torus.obj" --loops "$tmp/torus_loop.json" --coarse-to-fine yes
expect bad_subdivide "0 to 4" -- "$hqd" generate --genus 2 --subdivide 5 --out "$tmp/x.obj"
expect huge_subdivide "more than about 2M vertices" -- "$hqd" generate --genus 2 --resolution 200 --subdivide 4 --out "$tmp/x.obj"
expect param_bad_v "lsq or dual" -- "$hqd" param "$tmp/torus.obj" --loops "$tmp/torus_loop.json" --v-method best --out "$tmp/x.obj"
expect param_bad_poles "cones or error" -- "$hqd" param "$tmp/torus.obj" --loops "$tmp/torus_loop.json" --poles keep --out "$tmp/x.obj"
expect genus0 "genus 0" -- "$hqd" foliate "$tmp/octa.obj" --loops "$tmp/tri.json"
expect open "open" -- "$hqd" foliate "$tmp/open.obj" --loops "$tmp/tri.json"
expect nonmanifold "not manifold" -- "$hqd" foliate "$tmp/nonmanifold.obj" --loops "$tmp/tri.json"
expect truncated "cannot parse" -- "$hqd" info "$tmp/truncated.off"
expect garbage "cannot parse" -- "$hqd" info "$tmp/garbage.obj"
expect missing "cannot open" -- "$hqd" info "$tmp/none.off"
expect malformed_loops "not valid JSON" -- "$hqd" foliate "$tmp/g2.obj" --loops "$tmp/malformed.json"
expect missing_loops "cannot open loops file" -- "$hqd" foliate "$tmp/g2.obj" --loops "$tmp/none.json"
expect no_loops "no loops" -- "$hqd" foliate "$tmp/g2.obj" --loops "$tmp/empty.json"
expect negative_weight "weight must be positive" -- "$hqd" foliate "$tmp/g2.obj" --loops "$tmp/negative.json"
# A run stopped by the move cap is a solver error (exit 1) that says so.
EXPECT_RC=1 expect move_cap "which stopped at the move cap (.* moves; raise max_moves, --max-moves)" -- "$hqd" param "$tmp/g2.obj" --loops auto --max-moves 1000 --quiet --out "$tmp/x.obj"
expect light_weight "loop 1: weight 1e-07 is below 1e-06 of the largest weight (1); keep the weights within a factor of 1000000" -- "$hqd" foliate "$tmp/g2.obj" --loops "$tmp/light.json"
expect contractible_or_edge "loop 0" -- "$hqd" foliate "$tmp/g2.obj" --loops "$tmp/tri.json"
expect crossing "not disjoint" -- "$hqd" foliate "$tmp/g2.obj" --loops "$tmp/twice.json"
expect bad_method "three-step or gtp" -- "$hqd" foliate "$tmp/g2.obj" --loops "$tmp/g2_loops.json" --diffusion fast
# Number options: --tol a finite positive number, --max-moves an integer >= 0 (0: the default cap).
expect tol_inf "--tol must be a finite positive number, got 'inf'" -- "$hqd" foliate "$tmp/torus.obj" --loops "$tmp/torus_loop.json" --tol inf
expect tol_nan "--tol must be a finite positive number, got 'nan'" -- "$hqd" foliate "$tmp/torus.obj" --loops "$tmp/torus_loop.json" --tol nan
expect tol_zero "--tol must be a finite positive number, got '0'" -- "$hqd" param "$tmp/torus.obj" --loops "$tmp/torus_loop.json" --tol 0 --out "$tmp/x.obj"
expect tol_overflow "--tol is out of range, got '1e999'" -- "$hqd" foliate "$tmp/torus.obj" --loops "$tmp/torus_loop.json" --tol 1e999
expect tol_text "--tol must be a number, got 'small'" -- "$hqd" foliate "$tmp/torus.obj" --loops "$tmp/torus_loop.json" --tol small
expect max_moves_negative "--max-moves must be a positive integer (or 0 for the default), got '-5'" -- "$hqd" foliate "$tmp/torus.obj" --loops "$tmp/torus_loop.json" --max-moves -5
expect max_moves_fraction "--max-moves must be an integer, got '2.5'" -- "$hqd" param "$tmp/torus.obj" --loops "$tmp/torus_loop.json" --max-moves 2.5 --out "$tmp/x.obj"
expect param_foliation_out "unknown option --foliation-out" -- "$hqd" param "$tmp/torus.obj" --loops "$tmp/torus_loop.json" --foliation-out "$tmp/f.json" --out "$tmp/x.obj"
expect bad_option "unknown option" -- "$hqd" foliate "$tmp/g2.obj" --frobnicate
expect bad_genus "genus" -- "$hqd" generate --genus 0 --out "$tmp/x.obj"
expect too_many "--count must be between" -- "$hqd" loops "$tmp/torus.obj" --count 2
expect count_not_greedy "--count applies only to --mode greedy" -- "$hqd" loops "$tmp/g2.obj" --mode handles --count 2
expect bad_loop_mode "--mode must be handles, tunnels, pants or greedy, got 'best'" -- "$hqd" loops "$tmp/g2.obj" --mode best
expect bad_auto_mode "loop mode must be handles, tunnels or pants, got 'greedy'" -- "$hqd" foliate "$tmp/g2.obj" --loops auto:greedy
echo '{"loops": []}' >"$tmp/no_loops.json"
expect empty_loops_file "no_loops.json has no loops (--loops auto finds them)" -- "$hqd" param "$tmp/g2.obj" --loops "$tmp/no_loops.json" --out "$tmp/x.obj"
# A loops file whose name starts with "auto" is a file, not a loop mode.
cp "$tmp/malformed.json" "$tmp/auto_loops.json"
expect auto_named_file "loops file is not valid JSON" -- "$hqd" foliate "$tmp/g2.obj" --loops "$tmp/auto_loops.json"
expect auto_named_missing_file "cannot open loops file '.*/automatic.json'" -- "$hqd" foliate "$tmp/g2.obj" --loops "$tmp/automatic.json"
# A failing foliate or param still writes its --report: ok false, the error's kind and the same
# message as the stderr line; a report that cannot be written leaves just the error line.
# (With a 4th argument, the message is not compared: JSON escapes its quotes and bad bytes.)
report_says() {
  local name=$1 report=$2 kind=$3 loose=${4:-}
  local message
  message=$(sed 's/^error: //' "$tmp/err")
  if grep -q '"ok": false' "$report" && grep -q "\"kind\": \"$kind\"" "$report" &&
     { [ -n "$loose" ] || grep -qF "\"message\": \"$message\"" "$report"; }; then
    pass=$((pass + 1))
  else
    echo "FAIL $name: report $report:" >&2
    cat "$report" >&2
    fail=$((fail + 1))
  fi
}
echo stale >"$tmp/fail_report.json"
expect report_garbage "cannot parse" -- "$hqd" param "$tmp/garbage.obj" --loops auto --out "$tmp/x.obj" --report "$tmp/fail_report.json"
report_says report_garbage "$tmp/fail_report.json" invalid_input
expect report_genus0 "genus 0" -- "$hqd" foliate "$tmp/octa.obj" --loops "$tmp/tri.json" --report "$tmp/fail_report2.json"
report_says report_genus0 "$tmp/fail_report2.json" topology
expect report_unwritable "cannot write .*/no/such/dir/r.json.: there is no folder" -- "$hqd" foliate "$tmp/octa.obj" --loops "$tmp/tri.json" --report "$tmp/no/such/dir/r.json"
# A bad byte in the message (an unparseable loops file echoes it): still one line, and a report.
printf '{"loops": [\xff]}' >"$tmp/badbyte.json"
expect report_bad_byte "not valid JSON" -- "$hqd" foliate "$tmp/g2.obj" --loops "$tmp/badbyte.json" --report "$tmp/fail_report3.json"
report_says report_bad_byte "$tmp/fail_report3.json" invalid_input loose
# An unknown option takes no value, so the --report after it still counts.
expect report_after_unknown "unknown option --bogus" -- "$hqd" foliate "$tmp/g2.obj" --bogus --report "$tmp/fail_report4.json" --loops auto
report_says report_after_unknown "$tmp/fail_report4.json" invalid_input
# A failure never overwrites a file of its own command line.
cp "$tmp/g2_loops.json" "$tmp/g2_loops_copy.json"
expect report_is_loops "--report .*g2_loops_copy.json. is an input of this command" -- "$hqd" foliate "$tmp/g2.obj" --loops "$tmp/g2_loops_copy.json" --tol 0 --report "$tmp/g2_loops_copy.json"
if cmp -s "$tmp/g2_loops.json" "$tmp/g2_loops_copy.json"; then pass=$((pass + 1)); else
  echo "FAIL report_is_loops: the loops file was overwritten" >&2; fail=$((fail + 1)); fi
# An output that cannot be written is a failure: the report says so, not ok true.
expect report_output_fails "cannot write" -- "$hqd" foliate "$tmp/g2.obj" --loops "$tmp/g2_loops.json" --quiet --report "$tmp/fail_report5.json" --foliation-out "$tmp/no/such/dir/f.json"
report_says report_output_fails "$tmp/fail_report5.json" invalid_input
if "$hqd" foliate "$tmp/g2.obj" --loops "$tmp/g2_loops.json" --quiet --report "$tmp/ok_report.json" >/dev/null 2>&1 &&
   grep -q '"ok": true' "$tmp/ok_report.json"; then
  pass=$((pass + 1))
else
  echo "FAIL report_ok: no \"ok\": true in a successful run's report" >&2
  fail=$((fail + 1))
fi
# Outputs are checked before the run: never the mesh or loops file read (however the path is
# spelt), never a folder, in a folder that exists, one file per output; param writes only OBJ.
cp "$tmp/g2.obj" "$tmp/g2_copy.obj"
intact() {  # NAME: the input mesh is byte for byte what it was
  if cmp -s "$tmp/g2.obj" "$tmp/g2_copy.obj"; then pass=$((pass + 1)); else
    echo "FAIL $1: the input mesh was overwritten" >&2; fail=$((fail + 1)); cp "$tmp/g2_copy.obj" "$tmp/g2.obj"; fi
}
expect out_is_mesh "--out '.*/./g2.obj' is an input of this command; name another file" -- "$hqd" param "$tmp/g2.obj" --loops auto --out "$tmp/./g2.obj"
intact out_is_mesh
expect report_is_mesh "--report '.*/./g2.obj' is an input of this command" -- "$hqd" foliate "$tmp/g2.obj" --loops auto --report "$tmp/./g2.obj"
intact report_is_mesh
expect loops_out_is_mesh "--out '.*/g2.obj' is an input of this command" -- "$hqd" loops "$tmp/g2.obj" --out "$tmp/g2.obj"
intact loops_out_is_mesh
expect out_is_loops "--report '.*/g2_loops.json' is an input of this command" -- "$hqd" param "$tmp/g2.obj" --loops "$tmp/g2_loops.json" --out "$tmp/x.obj" --report "$tmp/g2_loops.json"
expect param_out_ply "param writes an OBJ file: --out must end in .obj, got '.*/x.ply'" -- "$hqd" param "$tmp/g2.obj" --loops auto --out "$tmp/x.ply"
expect out_no_folder "cannot write '.*/no/such/x.obj': there is no folder '.*/no/such'" -- "$hqd" param "$tmp/g2.obj" --loops auto --out "$tmp/no/such/x.obj"
mkdir -p "$tmp/folder.obj"
expect out_is_folder "--out '.*/folder.obj' is a folder, not a file" -- "$hqd" param "$tmp/g2.obj" --loops auto --out "$tmp/folder.obj"
expect mesh_is_folder "'.*/folder.obj' is a folder, not a mesh file" -- "$hqd" info "$tmp/folder.obj"
expect outputs_same "--uv-svg and --out name the same file" -- "$hqd" param "$tmp/g2.obj" --loops auto --out "$tmp/x.obj" --uv-svg "$tmp/x.obj"
# A loop's keys are "vertices", "weight" and "name": a misspelt weight is not silently 1.
sed 's/"weight"/"wieght"/' "$tmp/g2_loops.json" >"$tmp/misspelt.json"
expect misspelt_key 'loop 0: unknown key "wieght"' -- "$hqd" foliate "$tmp/g2.obj" --loops "$tmp/misspelt.json"
# A polyline that repeats its first vertex at the end is the same loop; a short run that works
# leaves nothing on stderr (no progress line in a log).
/usr/bin/env python3 - "$tmp/g2_loops.json" "$tmp/closed.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
d["loops"][0]["vertices"].append(d["loops"][0]["vertices"][0])
d["loops"][0]["name"] = "first"
json.dump(d, open(sys.argv[2], "w"))
PY
"$hqd" foliate "$tmp/g2.obj" --loops "$tmp/g2_loops.json" --quiet --foliation-out "$tmp/open_f.json" >/dev/null 2>&1
if "$hqd" param "$tmp/g2.obj" --loops "$tmp/closed.json" --out "$tmp/closed.obj" >/dev/null 2>"$tmp/closed_err" &&
   [ ! -s "$tmp/closed_err" ] &&
   "$hqd" foliate "$tmp/g2.obj" --loops "$tmp/closed.json" --quiet --foliation-out "$tmp/closed_f.json" >/dev/null 2>&1 &&
   cmp -s "$tmp/open_f.json" "$tmp/closed_f.json"; then
  pass=$((pass + 1))
else
  echo "FAIL closed_polyline: exit or stderr or foliation differs:" >&2
  cat "$tmp/closed_err" >&2
  fail=$((fail + 1))
fi
# Help is not an error: each command prints its own usage on stdout, exit 0, even beside a
# missing mesh; an unknown command still is one.
for c in info generate loops foliate param; do
  if "$hqd" "$c" /no/such/mesh.obj --help >"$tmp/help" 2>"$tmp/help_err" &&
     grep -q "^usage: hqd $c " "$tmp/help" && [ ! -s "$tmp/help_err" ]; then
    pass=$((pass + 1))
  else
    echo "FAIL help_$c" >&2
    fail=$((fail + 1))
  fi
done
EXPECT_RC=2 expect unknown_command "unknown command 'unwrap'" -- "$hqd" unwrap --help
for m in spot_3k.off bunny_3k.off; do
  [ -f "$shared/$m" ] && expect "$m" "genus 0" -- "$hqd" foliate "$shared/$m" --loops "$tmp/tri.json"
done
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
