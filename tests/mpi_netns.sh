#!/usr/bin/env bash
# Across a real network: three hosts made as Linux network namespaces on one bridge,
# OpenMPI's TCP transport only. Ranks 1 and 2 run in their own namespace, hostname and
# mount namespace, where the scene file's folder is hidden: the scene can only reach
# them through the broadcast of its bytes. The image must equal one process's.
set -u
BIN=$1
ROOT=$2
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
command -v mpirun >/dev/null || { echo "skip: mpirun not installed"; exit 77; }
command -v ip >/dev/null || { echo "skip: ip (iproute2) not installed"; exit 77; }
command -v unshare >/dev/null || { echo "skip: unshare (util-linux) not installed"; exit 77; }

TAG=rt$$
NS=("$TAG-0" "$TAG-1" "$TAG-2")
SW=$TAG-sw
WORK=$(mktemp -d)
cleanup() {
  for ns in "${NS[@]}" "$SW"; do ip netns pids "$ns" 2>/dev/null | xargs -r kill -9 2>/dev/null; done
  for ns in "${NS[@]}" "$SW"; do ip netns del "$ns" 2>/dev/null; done
  rm -rf "$WORK"
}
trap cleanup EXIT

if ! ip netns add "$SW" 2>"$WORK/err"; then
  echo "skip: this machine refuses network namespaces: $(cat "$WORK/err")"; exit 77
fi
set -e
ip -n "$SW" link add br0 type bridge
ip -n "$SW" link set br0 up
for i in 0 1 2; do
  ip netns add "${NS[$i]}"
  ip link add "$TAG-h$i" type veth peer name "$TAG-s$i"
  ip link set "$TAG-h$i" netns "${NS[$i]}"
  ip link set "$TAG-s$i" netns "$SW"
  ip -n "$SW" link set "$TAG-s$i" master br0 up
  ip -n "${NS[$i]}" link set lo up
  ip -n "${NS[$i]}" addr add "10.77.$(($$ % 200)).$((i + 1))/24" dev "$TAG-h$i"
  ip -n "${NS[$i]}" link set "$TAG-h$i" up
done
set +e
NET=10.77.$(($$ % 200))
if command -v ping >/dev/null; then
  ip netns exec "${NS[0]}" ping -c 1 -W 2 "$NET.3" >/dev/null 2>&1 || { echo "FAIL: hosts cannot reach each other"; exit 1; }
fi

# The scene lives in a folder the workers cannot see.
mkdir -p "$WORK/scenes"
cp "$ROOT/scenes/whitted.json" "$WORK/scenes/"

# mpirun starts its daemons through this in place of ssh: host, then the command.
cat >"$WORK/launch.sh" <<LAUNCH
#!/usr/bin/env bash
host=\$1; shift
i=\$(( \${host##*.} - 1 ))
exec ip netns exec "$TAG-\$i" unshare --uts --mount --propagation private \\
  sh -c "hostname node\$i && mount -t tmpfs none '$WORK/scenes' && exec \$*"
LAUNCH
chmod +x "$WORK/launch.sh"
if ! "$WORK/launch.sh" "$NET.2" test ! -e "$WORK/scenes/whitted.json"; then
  echo "FAIL: the scene file is visible on the worker hosts; the test would prove nothing"; exit 1
fi
printf '%s slots=1\n' "$NET.1" "$NET.2" "$NET.3" >"$WORK/hosts"

ARGS=(render "$WORK/scenes/whitted.json" --size 80x60 --aa 4 --step 2 --threads 1)
"$BIN" "${ARGS[@]}" -q -o "$WORK/ref.pfm" || { echo "FAIL: single-process render"; exit 1; }
fail=0
for sched in dynamic paper; do
  timeout 120 ip netns exec "${NS[0]}" mpirun --hostfile "$WORK/hosts" -np 3 \
    --mca plm_rsh_agent "$WORK/launch.sh" --mca plm_rsh_no_tree_spawn 1 \
    --mca pml ob1 --mca btl tcp,self --mca mtl ^ofi \
    --mca btl_tcp_if_include "$NET.0/24" --mca oob_tcp_if_include "$NET.0/24" \
    "$BIN" "${ARGS[@]}" --schedule $sched -o "$WORK/out.pfm" --report "$WORK/report.json" >"$WORK/log" 2>&1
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
exit $fail
