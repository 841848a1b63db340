#!/usr/bin/env bash
# Across a real network: three hosts made as Linux network namespaces on one bridge,
# OpenMPI's TCP transport only. Ranks 1 and 2 run in their own namespace, hostname and
# mount namespace, where the scene file's folder is hidden: the scene (a JSON scene, then an
# OBJ with its MTL file and texture images) can only reach them through the broadcast of
# its bytes. The image must equal one process's.
set -u
BIN=$1
ROOT=$2
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
command -v mpirun >/dev/null || { echo "skip: mpirun not installed"; exit 77; }
command -v ip >/dev/null || { echo "skip: ip (iproute2) not installed"; exit 77; }
command -v unshare >/dev/null || { echo "skip: unshare (util-linux) not installed"; exit 77; }

WORK=$(mktemp -d)
# shellcheck source=tests/lib/netns_hosts.sh
source "$ROOT/tests/lib/netns_hosts.sh"
trap 'netns_hosts_down; rm -rf "$WORK"' EXIT
netns_hosts_up "$WORK"
rc=$?
[[ $rc == 0 ]] || exit $rc

# The scene lives in a folder the workers cannot see.
cp "$ROOT/scenes/whitted.json" "$WORK/scenes/"
if ! "$WORK/launch.sh" "$NET.2" test ! -e "$WORK/scenes/whitted.json"; then
  echo "FAIL: the scene file is visible on the worker hosts; the test would prove nothing"; exit 1
fi

ARGS=(render "$WORK/scenes/whitted.json" --size 80x60 --aa 4 --step 2 --threads 1)
"$BIN" "${ARGS[@]}" -q -o "$WORK/ref.pfm" || { echo "FAIL: single-process render"; exit 1; }
fail=0
for sched in dynamic paper; do
  netns_mpirun -np 3 "$BIN" "${ARGS[@]}" --schedule $sched -o "$WORK/out.pfm" --report "$WORK/report.json" >"$WORK/log" 2>&1
  rc=$?
  if [ $rc != 0 ]; then echo "FAIL: $sched: mpirun exited $rc"; sed 's/^/  | /' "$WORK/log" | tail -30; fail=1; continue; fi
  if ! cmp -s "$WORK/out.pfm" "$WORK/ref.pfm"; then echo "FAIL: $sched: image differs from one process"; fail=1; continue; fi
  hosts=$(python3 -c "import json,sys; print(' '.join(r['host'] for r in json.load(open(sys.argv[1]))['per_rank']))" \
    "$WORK/report.json")
  case "$hosts" in
    *node1*node2*) echo "ok: $sched over TCP across namespaces ($hosts): identical image";;
    *) echo "FAIL: $sched: ranks did not run on the namespaced hosts ($hosts)"; fail=1;;
  esac
  grep '^rank ' "$WORK/log" | sed 's/^/  | /'
done

# A textured OBJ: its MTL file and images (a colour texture and a cut-out) are read by
# rank 0 alone and reach the workers inside the scene's bytes.
cp "$ROOT"/tests/data/textured/* "$WORK/scenes/"
if ! "$WORK/launch.sh" "$NET.2" test ! -e "$WORK/scenes/holes.png"; then
  echo "FAIL: the textures are visible on the worker hosts; the test would prove nothing"; exit 1
fi
ARGS=(render "$WORK/scenes/panels.obj" --size 80x60 --aa 4 --threads 1)
"$BIN" "${ARGS[@]}" -q -o "$WORK/ref.pfm" 2>/dev/null || { echo "FAIL: single-process textured render"; exit 1; }
netns_mpirun -np 3 "$BIN" "${ARGS[@]}" --schedule dynamic -q -o "$WORK/out.pfm" >"$WORK/log" 2>&1
rc=$?
if [ $rc != 0 ]; then
  echo "FAIL: textured: mpirun exited $rc"; sed 's/^/  | /' "$WORK/log" | tail -30; fail=1
elif ! cmp -s "$WORK/out.pfm" "$WORK/ref.pfm"; then
  echo "FAIL: textured: image differs from one process"; fail=1
else
  echo "ok: textured OBJ with its images hidden from the workers: identical image"
fi
exit $fail
