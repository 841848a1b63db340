# Three hosts as Linux network namespaces on one bridge, for MPI runs over real TCP.
# Sourced by tests/mpi_netns.sh, tests/mpi_shaped_link.sh and bench/shaped-link.sh.
#
#   netns_hosts_up WORK     makes the hosts; sets NET (their /24), NS (their names) and
#                           writes WORK/launch.sh (mpirun's agent in place of ssh) and
#                           WORK/hosts (a hostfile, one slot each); returns 77 where the
#                           machine refuses namespaces
#   netns_mpirun ARGS...    mpirun from host 0 across the three hosts, TCP only, ended
#                           after NETNS_TIMEOUT seconds (120)
#   netns_shape RATE        shapes the traffic into host 0 (rank 0) with tc's token
#                           bucket, e.g. 100mbit; "none" removes the shaping
#   netns_hosts_down        removes everything (also run on exit)
#
# Inside the hosts, ranks 1 and 2 get their own hostname and a tmpfs over WORK/scenes,
# so files there reach them only through rowtrace's broadcast.

NETNS_TAG=rt$$
NS=("$NETNS_TAG-0" "$NETNS_TAG-1" "$NETNS_TAG-2")
NETNS_SWITCH=$NETNS_TAG-sw
NET=10.77.$(($$ % 200))
NETNS_WORK=

netns_hosts_down() {
  local ns
  for ns in "${NS[@]}" "$NETNS_SWITCH"; do ip netns pids "$ns" 2>/dev/null | xargs -r kill -9 2>/dev/null; done
  for ns in "${NS[@]}" "$NETNS_SWITCH"; do ip netns del "$ns" 2>/dev/null; done
  return 0
}

netns_hosts_up() {
  NETNS_WORK=$1
  command -v ip >/dev/null || { echo "skip: ip (iproute2) not installed"; return 77; }
  command -v unshare >/dev/null || { echo "skip: unshare (util-linux) not installed"; return 77; }
  if ! ip netns add "$NETNS_SWITCH" 2>"$NETNS_WORK/netns-err"; then
    echo "skip: this machine refuses network namespaces: $(cat "$NETNS_WORK/netns-err")"
    return 77
  fi
  ip -n "$NETNS_SWITCH" link add br0 type bridge || return 1
  ip -n "$NETNS_SWITCH" link set br0 up || return 1
  local i
  for i in 0 1 2; do
    ip netns add "${NS[$i]}" &&
      ip link add "$NETNS_TAG-h$i" type veth peer name "$NETNS_TAG-s$i" &&
      ip link set "$NETNS_TAG-h$i" netns "${NS[$i]}" &&
      ip link set "$NETNS_TAG-s$i" netns "$NETNS_SWITCH" &&
      ip -n "$NETNS_SWITCH" link set "$NETNS_TAG-s$i" master br0 up &&
      ip -n "${NS[$i]}" link set lo up &&
      ip -n "${NS[$i]}" addr add "$NET.$((i + 1))/24" dev "$NETNS_TAG-h$i" &&
      ip -n "${NS[$i]}" link set "$NETNS_TAG-h$i" up || return 1
  done
  if command -v ping >/dev/null; then
    ip netns exec "${NS[0]}" ping -c 1 -W 2 "$NET.3" >/dev/null 2>&1 || { echo "FAIL: hosts cannot reach each other"; return 1; }
  fi
  mkdir -p "$NETNS_WORK/scenes"
  # mpirun starts its daemons through this in place of ssh: host, then the command.
  cat >"$NETNS_WORK/launch.sh" <<LAUNCH
#!/usr/bin/env bash
host=\$1; shift
i=\$(( \${host##*.} - 1 ))
exec ip netns exec "$NETNS_TAG-\$i" unshare --uts --mount --propagation private \\
  sh -c "hostname node\$i && mount -t tmpfs none '$NETNS_WORK/scenes' && exec \$*"
LAUNCH
  chmod +x "$NETNS_WORK/launch.sh"
  printf '%s slots=1\n' "$NET.1" "$NET.2" "$NET.3" >"$NETNS_WORK/hosts"
}

netns_mpirun() {
  timeout "${NETNS_TIMEOUT:-120}" ip netns exec "${NS[0]}" mpirun --hostfile "$NETNS_WORK/hosts" \
    --mca plm_rsh_agent "$NETNS_WORK/launch.sh" --mca plm_rsh_no_tree_spawn 1 \
    --mca pml ob1 --mca btl tcp,self --mca mtl ^ofi \
    --mca btl_tcp_if_include "$NET.0/24" --mca oob_tcp_if_include "$NET.0/24" "$@"
}

# The switch's port towards host 0 carries everything the workers send rank 0.
netns_shape() {
  local dev=$NETNS_TAG-s0
  ip netns exec "$NETNS_SWITCH" tc qdisc del dev "$dev" root 2>/dev/null
  [[ $1 == none ]] && return 0
  # A bucket of at least 1 ms at the rate, and never under 32 KB, so that the token
  # bucket and not its burst decides the speed; packets wait at most 100 ms.
  ip netns exec "$NETNS_SWITCH" tc qdisc add dev "$dev" root tbf rate "$1" burst 64kb latency 100ms
}
