"""Driver of bench/simulate-check.sh: real MPI renders against `rowtrace simulate`.

Each real run is paired with a profile taken just before it (a local render with the rank's
threads),
so that both see the same load on this shared machine. Two predictions per run:

- cross: from the paired local profile, with this machine's cores shared among the ranks'
  threads: the model's whole claim (band costs, core sharing, schedule, messages);
- replay: from the run's own --profile, its band times already slowed by whatever shared
  the cores, told there are enough cores: the schedule and message model alone.
"""
import csv
import datetime
import json
import os
import statistics
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

build, out, quick = sys.argv[1], sys.argv[2], sys.argv[3] == "1"
rowtrace = os.path.join(build, "rowtrace")
cores = os.cpu_count()
sizes = os.environ.get("SIM_CHECK_SIZES", "600x600 1800x1200").split()
schedules = ["paper", "interleaved", "dynamic"]
pairs = {"600x600": 3 if quick else 5, "1800x1200": 1 if quick else 3}
tolerance = 15.0
mpirun = common.MPIRUN
env = common.ENV
os.makedirs(out, exist_ok=True)


def run(cmd):
    subprocess.run(cmd, check=True, env=env)


def render_seconds(report):
    return json.load(open(report))["seconds"]["render"]


def simulate(profile, width, np, threads, schedule, cores_per_node):
    res = subprocess.run([rowtrace, "simulate", "--profile", profile, "--width", str(width), "--network", "local",
                          "--cores-per-node", str(cores_per_node), "--ranks-per-node", "3", "--threads",
                          str(threads), "--workers", str(np), "--schedule", schedule, "--json"], check=True, capture_output=True, text=True)
    return json.loads(res.stdout)[0]


rows = []
for size in sizes:
    width = int(size.split("x")[0])
    for schedule in schedules:
        for np in (1, 2, 3):
            threads = max(1, cores // np)
            measured, cross, replay, cross_err, replay_err = [], [], [], [], []
            oversubscribed = False
            for i in range(pairs[size]):
                prof = os.path.join(out, "profile.csv")
                own = os.path.join(out, "own.csv")
                report = os.path.join(out, "run.json")
                # Threads of one process slow each other down here (see docs/results.md), so the
                # profile is taken with as many threads as each rank will have.
                run([rowtrace, "render", "whitted", "--size", size, "--aa", "4", "--threads", str(threads),
                     "--quiet", "--no-image", "--profile", prof])
                run(mpirun + ["-np", str(np), rowtrace, "render", "whitted", "--size", size, "--aa", "4", "--threads",
                              str(threads), "--schedule", schedule, "--quiet", "--no-image", "--report", report, "--profile", own])
                m = render_seconds(report)
                c = simulate(prof, width, np, threads, schedule, cores)
                r = simulate(own, width, np, threads, schedule, max(cores, np * threads))
                oversubscribed = c["oversubscribed"]
                measured.append(m)
                cross.append(c["seconds"])
                replay.append(r["seconds"])
                cross_err.append(100 * (c["seconds"] - m) / m)
                replay_err.append(100 * (r["seconds"] - m) / m)
            row = {"size": size, "schedule": schedule, "ranks": np, "threads": threads,
                   "oversubscribed": oversubscribed, "measured_s": statistics.median(measured),
                   "runs_s": " ".join("%.3f" % v for v in measured), "cross_s": statistics.median(cross),
                   "cross_error_pct": statistics.median(cross_err), "replay_s": statistics.median(replay),
                   "replay_error_pct": statistics.median(replay_err)}
            rows.append(row)
            print("%(size)s %(schedule)s np=%(ranks)d: measured %(measured_s).3f s, cross %(cross_s).3f s "
                  "(%(cross_error_pct)+.1f %%), replay %(replay_s).3f s (%(replay_error_pct)+.1f %%)" % row,
                  flush=True)

with open(os.path.join(out, "check.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
    w.writeheader()
    w.writerows(rows)
json.dump(rows, open(os.path.join(out, "check.json"), "w"), indent=2)

worst_cross = max(abs(r["cross_error_pct"]) for r in rows)
worst_replay = max(abs(r["replay_error_pct"]) for r in rows)
mean_cross = statistics.mean(abs(r["cross_error_pct"]) for r in rows)
machine = subprocess.run(["bash", "-c", "source bench/lib.sh; ROWTRACE=%s bench_machine" % rowtrace],
                         capture_output=True, text=True).stdout.strip()
load = open("/proc/loadavg").read().split()[:3]
with open(os.path.join(out, "check.md"), "w") as f:
    p = lambda s="": print(s, file=f)
    p("## The scaling model against real runs")
    p()
    p("Machine: %s; load average %s while it ran (the machine is shared: other work competes for" % (
        machine, " ".join(load)))
    p("the two cores, so single runs vary by tens of per cent). Produced by `bench/simulate-check.sh`%s on %s." % (
        " --quick" if quick else "", datetime.date.today()))
    p()
    p("`whitted --aa 4`, `mpirun --oversubscribe --bind-to none -np N`, render seconds from the report")
    p("(MPI_Wtime). Each run is paired with a local profile taken just before it with the same")
    p("threads per process; the medians of")
    p("%d (600x600) and %d (1800x1200) pairs are shown. *cross*: predicted from the local profile" % (
        pairs["600x600"], pairs["1800x1200"]))
    p("with `--network local --cores-per-node %d`, cores shared among the ranks' threads (3 ranks" % cores)
    p("oversubscribe the 2 cores). *replay*: predicted from the run's own `--profile` (its band")
    p("times already include the sharing), which checks the schedule and message model alone.")
    p()
    p("| size | schedule | ranks | threads/rank | measured s | runs (s) | cross s | error | replay s | error |")
    p("| --- | --- | ---: | ---: | ---: | --- | ---: | ---: | ---: | ---: |")
    for r in rows:
        p("| %s | %s | %d%s | %d | %.3f | %s | %.3f | %+.1f %% | %.3f | %+.1f %% |" % (
            r["size"], r["schedule"], r["ranks"], " (oversubscribed)" if r["oversubscribed"] else "", r["threads"],
            r["measured_s"], r["runs_s"], r["cross_s"], r["cross_error_pct"], r["replay_s"], r["replay_error_pct"]))
    p()
    p("Largest error: cross %.1f %% (mean %.1f %%), replay %.1f %%; the bound is %g %%." % (
        worst_cross, mean_cross, worst_replay, tolerance))
print("worst error: cross %.1f %%, replay %.1f %%" % (worst_cross, worst_replay))
sys.exit(0 if worst_replay <= tolerance else 3)
