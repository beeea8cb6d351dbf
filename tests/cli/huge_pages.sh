#!/usr/bin/env bash
# The command's restart on huge pages (run_on_huge_pages in native/cli/main.cpp) changes nothing
# but its memory's page size: the same UV file, report and exit status as a run told not to
# restart (GLIBC_TUNABLES=glibc.malloc.hugetlb=0), also beside another tunable, and a bad input
# still gets its one error line and status 2, and the process keeps its name.  (Where the
# kernel's huge-page mode is not "madvise" no run restarts, and the checks hold trivially.)
# usage: huge_pages.sh HQD_BINARY
set -u
hqd=$1
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail=0
check() {
  if eval "$2"; then :; else
    echo "FAIL $1" >&2
    fail=$((fail + 1))
  fi
}
"$hqd" generate --genus 2 --resolution 16 --out "$tmp/g2.obj" >/dev/null || { echo "generate failed" >&2; exit 1; }
run() {  # run NAME [ENV=VALUE]: param with that environment
  local name=$1
  shift
  env -u GLIBC_TUNABLES "$@" "$hqd" param "$tmp/g2.obj" --loops auto --out "$tmp/$name.obj" \
    --report "$tmp/$name.json" --quiet >"$tmp/$name.out" 2>"$tmp/$name.err"
  echo $? >"$tmp/$name.rc"
}
run default
run opted_out GLIBC_TUNABLES=glibc.malloc.hugetlb=0
run other GLIBC_TUNABLES=glibc.malloc.tcache_count=0
for name in default opted_out other; do
  check "$name exit status" "[ \"\$(cat $tmp/$name.rc)\" = 0 ]"
  check "$name stderr empty" "[ ! -s $tmp/$name.err ]"
done
check "same UV file (opted out)" "cmp -s $tmp/default.obj $tmp/opted_out.obj"
check "same UV file (other tunable)" "cmp -s $tmp/default.obj $tmp/other.obj"
# The reports agree but for their timings.
same_report() {
  /usr/bin/python3 - "$1" "$2" <<'PY'
import json, sys
def drop(x):
    if isinstance(x, dict):
        return {k: drop(v) for k, v in x.items() if "seconds" not in k and k != "timings_s"}
    if isinstance(x, list):
        return [drop(v) for v in x]
    return x
a, b = (drop(json.load(open(p))) for p in sys.argv[1:3])
sys.exit(0 if a == b and a.get("ok") is True else 1)
PY
}
check "same report (opted out)" "same_report $tmp/default.json $tmp/opted_out.json"
check "same report (other tunable)" "same_report $tmp/default.json $tmp/other.json"
# The restarted process keeps the binary's name (ps, pkill), sampled while a run goes on (the
# samples before the shell's fork has exec'd hqd name bash or env, and are left out); where the
# kernel's mode is "madvise" the run did restart (its environment has the tunable).
"$hqd" generate --genus 2 --resolution 40 --out "$tmp/g2_40.obj" >/dev/null
env -u GLIBC_TUNABLES "$hqd" param "$tmp/g2_40.obj" --loops auto --out "$tmp/named.obj" --quiet >/dev/null 2>&1 &
pid=$!
want=$(basename "$hqd" | cut -c1-15)
names=""
restarted=no
while kill -0 "$pid" 2>/dev/null; do
  name=$(cat "/proc/$pid/comm" 2>/dev/null) || break
  case "$names$name" in
    "$want"*) names="$names$name " ;;
  esac
  if [ -n "$names" ] && tr '\0' '\n' <"/proc/$pid/environ" 2>/dev/null | grep -q '^GLIBC_TUNABLES=.*glibc.malloc.hugetlb=1'; then
    restarted=yes
  fi
  sleep 0.01
done
wait "$pid"
check "named run status" "[ $? = 0 ]"
for name in $names; do
  check "process name $name" "[ \"$name\" = \"$want\" ]"
done
# The restart's conditions: the kernel's mode "madvise" and glibc 2.35 or later.
glibc=$(getconf GNU_LIBC_VERSION 2>/dev/null | awk '{print $2}')
if grep -q '\[madvise\]' /sys/kernel/mm/transparent_hugepage/enabled 2>/dev/null && [ -n "$glibc" ] &&
  [ "$(printf '%s\n2.35\n' "$glibc" | sort -V | head -1)" = 2.35 ]; then
  check "sampled the restarted run" "[ -n \"$names\" ]"
  check "the run restarted with the tunable" "[ $restarted = yes ]"
fi
# A bad input: one error line, status 2, as without the restart.
env -u GLIBC_TUNABLES "$hqd" param "$tmp/missing.obj" --loops auto --out "$tmp/x.obj" >"$tmp/bad.out" 2>"$tmp/bad.err"
rc=$?
check "bad input status" "[ $rc = 2 ]"
check "bad input one error line" "[ \"\$(wc -l <$tmp/bad.err)\" = 1 ] && grep -q '^error: ' $tmp/bad.err"
if [ "$fail" -gt 0 ]; then exit 1; fi
echo "all passed"
