#!/usr/bin/env bash
# Under a real Slurm, started and stopped by this test: munged, slurmctld and slurmd on
# this host, a generated slurm.conf (proctrack/linuxproc, task/none), all state in a
# temporary folder, every daemon stopped by its PID at the end. Runs the job script with
# overrides and with srun, srun --mpi=pmix, salloc + mpirun; checks each image against
# one process's; requeues a job mid-render and checks it finishes from its journal; a
# new job pointed at an old journal continues it; a bare srun -n 2 is refused.
# `make test-slurm` installs slurm-wlm and munge.
set -u
BIN=$(realpath "$1")
ROOT=$(realpath "$2")
for tool in slurmctld slurmd munged sbatch srun salloc scontrol mpirun; do
  command -v $tool >/dev/null || { echo "skip: $tool not installed (make test-slurm installs Slurm)"; exit 77; }
done
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
WORK=$(mktemp -d)
stop() {
  local pid
  for f in "$WORK"/slurmd.pid "$WORK"/slurmctld.pid "$WORK"/munge/munged.pid; do
    [[ -s $f ]] || continue
    pid=$(cat "$f")
    kill "$pid" 2>/dev/null
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null
  done
  rm -rf "$WORK"
}
trap stop EXIT

# munge, with its own key and socket.
mkdir -p "$WORK/munge" "$WORK/state" "$WORK/spool" "$WORK/jobs/out"
chmod 700 "$WORK/munge"
head -c 1024 /dev/urandom >"$WORK/munge/munge.key"
chmod 400 "$WORK/munge/munge.key"
munged -f --socket="$WORK/munge/socket" --key-file="$WORK/munge/munge.key" --log-file="$WORK/munge/log" \
  --pid-file="$WORK/munge/munged.pid" --seed-file="$WORK/munge/seed" ||
  { echo "skip: munged would not start here"; exit 77; }

host=$(hostname)
port=$((17000 + ($$ % 1000) * 2))
export SLURM_CONF=$WORK/slurm.conf
cat >"$SLURM_CONF" <<CONF
ClusterName=rowtrace-test
SlurmctldHost=$host(127.0.0.1)
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$WORK/munge/socket
CredType=cred/munge
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/slurmctld.log
SlurmdLogFile=$WORK/slurmd.log
SlurmctldPort=$port
SlurmdPort=$((port + 1))
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
JobRequeue=1
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
NodeName=$host NodeAddr=127.0.0.1 CPUs=$(nproc) State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
slurmctld -f "$SLURM_CONF" || { echo "FAIL: slurmctld would not start"; cat "$WORK/slurmctld.log"; exit 1; }
slurmd -f "$SLURM_CONF" -N "$host" || { echo "FAIL: slurmd would not start"; cat "$WORK/slurmd.log"; exit 1; }
for _ in $(seq 100); do
  [[ $(sinfo -h -o %t 2>/dev/null) == idle ]] && break
  sleep 0.2
done
[[ $(sinfo -h -o %t 2>/dev/null) == idle ]] || { echo "FAIL: the node never came up"; tail "$WORK"/*.log; exit 1; }
echo "ok: a one-node Slurm is up ($(sinfo -h -o '%P %D %c'))"

cd "$WORK/jobs" || exit 1
fail=0
SMALL=(--size 96x64 --aa 4)
"$BIN" render whitted "${SMALL[@]}" -q -o ref.png || { echo "FAIL: single-process render"; exit 1; }
"$BIN" render whitted --size 160x160 --aa 576 -q -o slow-ref.png || { echo "FAIL: single-process render"; exit 1; }

wait_job() {  # job id: waits until it has left the queue
  for _ in $(seq 600); do
    [[ -z $(squeue -h -j "$1" -o %T 2>/dev/null) ]] && return 0
    sleep 0.2
  done
  echo "FAIL: job $1 still queued after 120 s"; scancel "$1"; return 1
}
same_image() {  # label, image, reference
  if cmp -s "$2" "$3"; then echo "ok: $1: identical to one process"; else echo "FAIL: $1: image differs or is missing"; fail=1; fi
}
check_report() {  # label, report, ranks, threads per rank
  python3 - "$@" <<'PY' || fail=1
import json, sys
label, path, ranks, threads = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
r = json.load(open(path))
got = (r["ranks"], [p["threads"] for p in r["per_rank"]])
if got != (ranks, [threads] * ranks):
    print("FAIL: %s: ranks and threads %r, want %d ranks of %d" % (label, got, ranks, threads)); sys.exit(1)
PY
}

# The job script, its defaults overridden by the arguments; one rank per task.
export ROWTRACE=$BIN
for launch in mpirun srun; do
  id=$(LAUNCH=$launch sbatch --parsable --nodes=1 --ntasks-per-node=2 --cpus-per-task=1 \
    "$ROOT/scripts/jobs/slurm.sh" whitted "${SMALL[@]}" -q) || { echo "FAIL: sbatch refused the job script"; fail=1; continue; }
  wait_job "$id" || { fail=1; continue; }
  same_image "sbatch slurm.sh (LAUNCH=$launch, --ntasks-per-node=2)" "out/rowtrace-$id.png" ref.png
  check_report "sbatch slurm.sh (LAUNCH=$launch)" "out/rowtrace-$id.json" 2 1
done

# In a fresh, empty folder, as a user copies the sbatch line: the job runs, its log lands
# beside it and the image in out/, which the job creates.
mkdir "$WORK/empty" && cd "$WORK/empty" || exit 1
id=$(sbatch --parsable --nodes=1 --ntasks-per-node=2 --cpus-per-task=1 "$ROOT/scripts/jobs/slurm.sh" whitted \
  "${SMALL[@]}" -q) || { echo "FAIL: sbatch refused the job script in an empty folder"; fail=1; }
if [[ -n $id ]] && wait_job "$id"; then
  state=$(scontrol show job "$id" 2>/dev/null | grep -o 'JobState=[A-Z]*')
  if grep -q "^image: .*out/rowtrace-$id.png" "rowtrace-$id.log" 2>/dev/null; then
    same_image "sbatch slurm.sh in an empty folder" "out/rowtrace-$id.png" ../jobs/ref.png
  else
    echo "FAIL: sbatch in an empty folder: no log saying where the image is ($state; files: $(ls -R | tr '\n' ' '))"; fail=1
  fi
fi
cd "$WORK/jobs" || exit 1

# Direct launches.
timeout 120 srun --mpi=pmix -n 2 "$BIN" render whitted "${SMALL[@]}" -q -o pmix.png --report pmix.json >log 2>&1 ||
  { echo "FAIL: srun --mpi=pmix"; cat log; fail=1; }
same_image "srun --mpi=pmix -n 2" pmix.png ref.png
check_report "srun --mpi=pmix -n 2" pmix.json 2 1
timeout 120 salloc -n 2 mpirun --mca pml ob1 --mca btl vader,self,tcp --mca mtl ^ofi --bind-to none "$BIN" render \
  whitted "${SMALL[@]}" -q -o salloc.png >log 2>&1 || { echo "FAIL: salloc mpirun"; cat log; fail=1; }
same_image "salloc -n 2 mpirun" salloc.png ref.png
timeout 120 srun -n 2 "$BIN" render whitted "${SMALL[@]}" -q -o bare.png >log 2>&1
rc=$?
if [[ $rc == 0 || -e bare.png || $(grep -c '^error: srun started 2 copies' log) != 1 ]]; then
  echo "FAIL: a bare srun -n 2 was not refused with one line (exit $rc):"; cat log; fail=1
else
  echo "ok: a bare srun -n 2 is refused: $(grep '^error' log | cut -c1-90)..."
fi

timeout 120 srun --mpi=pmi2 -n 2 "$BIN" render whitted "${SMALL[@]}" -q -o pmi2.png >log 2>&1
rc=$?
if [[ $rc != 2 || -e pmi2.png || $(grep -c '^error: .*--mpi=pmix' log) != 1 ]]; then
  echo "FAIL: srun --mpi=pmi2 was not refused with one line (exit $rc):"; cat log; fail=1
else
  echo "ok: srun --mpi=pmi2 is refused with one line"
fi

# Requeued mid-render: the job keeps its id and journal, and renders only what is missing.
id=$(sbatch --parsable --nodes=1 --ntasks-per-node=2 --cpus-per-task=1 "$ROOT/scripts/jobs/slurm.sh" whitted \
  --size 160x160 --aa 576 -q)
journal=out/rowtrace-$id.journal
for _ in $(seq 600); do [[ $(stat -c %s "$journal" 2>/dev/null || echo 0) -gt 40000 ]] && break; sleep 0.05; done
if [[ -n $(squeue -h -j "$id" -o %T) ]]; then
  # Killed at once (a requeue's SIGTERM can take seconds to land on a loaded machine, and
  # the render may finish meanwhile), then requeued as a preempted job would be.
  scancel --signal=KILL --full "$id"
  for _ in $(seq 100); do [[ -z $(squeue -h -j "$id" -t R,CG -o %T) ]] && break; sleep 0.1; done
  scontrol requeue "$id" && sleep 0.5 && scontrol update JobId="$id" StartTime=now
  wait_job "$id" || fail=1
  same_image "a requeued job" "out/rowtrace-$id.png" slow-ref.png
  grep -q "restart 1, .*resuming" "rowtrace-$id.log" || { echo "FAIL: the requeued job did not resume"; cat "rowtrace-$id.log"; fail=1; }
  python3 -c 'import json,sys; n=json.load(open(sys.argv[1]))["resumed_rows"]; print("ok: the requeued job took %d of 160 rows from its journal" % n); sys.exit(0 if 0 < n < 160 else 1)' \
    "out/rowtrace-$id.json" || { echo "FAIL: resumed rows out of range"; fail=1; }
else
  echo "FAIL: the slow job ended before it could be requeued"; fail=1
fi

# A new job pointed at that journal continues it (here: nothing is left to render).
id2=$(JOURNAL=$PWD/$journal sbatch --parsable --nodes=1 --ntasks-per-node=1 --cpus-per-task=2 \
  "$ROOT/scripts/jobs/slurm.sh" whitted --size 160x160 --aa 576 -q)
wait_job "$id2" || fail=1
same_image "a new job given an old journal" "out/rowtrace-$id2.png" slow-ref.png
python3 -c 'import json,sys; sys.exit(0 if json.load(open(sys.argv[1]))["resumed_rows"] == 160 else 1)' \
  "out/rowtrace-$id2.json" || { echo "FAIL: the new job did not take its rows from the old journal"; fail=1; }
exit $fail
