#!/usr/bin/env bash
# Installed as a cluster user installs it: cmake --install into a fresh prefix, then from
# an empty folder the installed binary renders a shipped scene by name, lists the shipped
# scenes, and an MPI render runs through the installed job script's launch line with the
# installed binary found on PATH.
set -u
BIN=$(realpath "$1")
build=$(dirname "$BIN")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
prefix=$tmp/prefix
cmake --install "$build" --prefix "$prefix" >"$tmp/log" 2>&1 || { echo "FAIL: cmake --install"; cat "$tmp/log"; exit 1; }
fail=0
for f in bin/rowtrace share/rowtrace/scenes/spd/teapot-3.nff share/rowtrace/jobs/slurm.sh share/rowtrace/jobs/hostfile.sh \
  share/doc/rowtrace/README.md share/doc/rowtrace/cluster.md; do
  [[ -e $prefix/$f ]] || { echo "FAIL: $f not installed"; fail=1; }
done
if command -v help2man >/dev/null; then
  [[ -s $prefix/share/man/man1/rowtrace.1 ]] && grep -q -- "--aa" "$prefix/share/man/man1/rowtrace.1" ||
    { echo "FAIL: no man page with the render options"; fail=1; }
fi
mkdir "$tmp/empty" && cd "$tmp/empty" || exit 1
"$prefix/bin/rowtrace" render teapot-3 --size 48x48 -q || { echo "FAIL: the installed binary cannot render teapot-3"; fail=1; }
[[ -s teapot-3.png ]] || { echo "FAIL: no teapot-3.png"; fail=1; }
"$prefix/bin/rowtrace" scenes | grep -q "^teapot-3 *$prefix/share/rowtrace/scenes/spd/teapot-3.nff" ||
  { echo "FAIL: rowtrace scenes does not list the installed teapot-3:"; "$prefix/bin/rowtrace" scenes; fail=1; }
"$prefix/bin/rowtrace" render no-such-scene -q 2>"$tmp/err"
[[ $? == 2 ]] && grep -q "unknown scene 'no-such-scene'" "$tmp/err" || { echo "FAIL: an unknown name"; cat "$tmp/err"; fail=1; }
# The job script's launch line, with the installed binary on PATH and no build folder.
if command -v mpirun >/dev/null; then
  export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  printf 'localhost slots=2\n' >hosts
  if PATH=$prefix/bin:$PATH OUT=$tmp/empty/out SIZE=48x48 timeout 120 "$prefix/share/rowtrace/jobs/hostfile.sh" hosts \
      teapot-3 -q --report "$tmp/empty/out/r.json" >"$tmp/log" 2>&1; then
    cmp -s out/cluster.png teapot-3.png || { echo "FAIL: the job script's image differs from one process's"; fail=1; }
    grep -q '"ranks": 2' out/r.json || { echo "FAIL: the job script did not run 2 ranks"; fail=1; }
  else
    echo "FAIL: the installed hostfile.sh"; cat "$tmp/log"; fail=1
  fi
fi
((fail == 0)) && echo "ok: installed into a prefix: renders shipped scenes by name, its job script runs 2 ranks"
exit $fail
