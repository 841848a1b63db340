"""Driver of bench/paper.sh: the 2013 paper's grid, with the paper's method and rowtrace's.

Every run is `mpirun -np N rowtrace render whitted --aa 4 --threads 1`: one thread per
process, as the paper ran one process per core. The paper's method is `--schedule paper
--similar color`; rowtrace's is its defaults, `--schedule dynamic --similar object`.
"""
import csv
import datetime
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402
import time

build, out, quick = sys.argv[1], sys.argv[2], sys.argv[3] == "1"
rowtrace = os.path.join(build, "rowtrace")
cores = os.cpu_count()
mpirun = common.MPIRUN
env = common.ENV
methods = {"paper": ["--schedule", "paper", "--similar", "color"],
           "rowtrace": ["--schedule", "dynamic", "--similar", "object"]}
# The paper's figures: serial seconds, and its best setting with the gains it reports.
paper = {"600x600": {"serial": 47.7, "procs": 5, "step": 3, "koef": 3, "over_serial": 82, "over_nointerp": 11},
         "1800x1200": {"serial": 98.7, "procs": 5, "step": 3, "koef": 4, "over_serial": 62, "over_nointerp": 16}}
if quick:
    grid = {"600x600": {"procs": [1, 3, 5], "steps": [1, 2, 3], "koefs": [1, 3, 5]},
            "1800x1200": {"procs": [1, 5], "steps": [1, 3], "koefs": [3, 4]}}
else:
    grid = {size: {"procs": [1, 3, 4, 5], "steps": [1, 2, 3], "koefs": [1, 2, 3, 4, 5]} for size in paper}
os.makedirs(out, exist_ok=True)
started = time.time()

rows = []
report = os.path.join(out, "run.json")
for size, g in grid.items():
    for method, flags in methods.items():
        for procs in g["procs"]:
            for step in g["steps"]:
                for koef in ([0] if step == 1 else g["koefs"]):
                    cmd = mpirun + ["-np", str(procs), rowtrace, "render", "whitted", "--size", size, "--aa", "4",
                                    "--threads", "1", "--step", str(step), "--quiet", "--no-image", "--report", report] + flags
                    if step > 1:
                        cmd += ["--koef", str(koef)]
                    subprocess.run(cmd, check=True, env=env)
                    r = json.load(open(report))
                    row = {"size": size, "method": method, "processes": procs, "step": step,
                           "koef": koef if step > 1 else "", "seconds": r["seconds"]["render"],
                           "startup_seconds": r["seconds"]["startup"],
                           "traced_fraction": r["traced_pixels"] / r["pixels"],
                           "oversubscribed": procs > cores}
                    rows.append(row)
                    print("%(size)s %(method)s np=%(processes)d step=%(step)d koef=%(koef)s: %(seconds).3f s" % row,
                          flush=True)
elapsed = time.time() - started

with open(os.path.join(out, "paper.csv"), "w", newline="") as f:
    w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
    w.writeheader()
    w.writerows(rows)
json.dump(rows, open(os.path.join(out, "paper.json"), "w"), indent=2)


def find(size, method, procs, step, koef=""):
    for r in rows:
        if (r["size"], r["method"], r["processes"], r["step"], r["koef"]) == (size, method, procs, step, koef):
            return r
    return None


def gain(ref, t):
    return "%+.0f %%" % (100 * (ref / t - 1)) if ref and t else "n/a"


machine = subprocess.run(["bash", "-c", "source bench/lib.sh; ROWTRACE=%s bench_machine" % rowtrace],
                         capture_output=True, text=True).stdout.strip()
load = " ".join(open("/proc/loadavg").read().split()[:3])
lines = []
p = lines.append
p("## The paper's grid (Malcheva & Yunis, NeClus, 2013)")
p("")
p("Machine: %s; **%d cores**, so runs with more processes than cores are oversubscribed" % (machine, cores))
p("(marked *); under the paper's schedule rank 0 only gathers rows, so N processes render on")
p("N-1. Load average %s: the machine is shared and single runs vary by tens of per cent." % load)
p("Produced by `bench/paper.sh%s` on %s in %.0f s; one run per point." % (
    " --quick" if quick else "", datetime.date.today(), elapsed))
p("")
p("`mpirun -np N rowtrace render whitted --aa 4 --threads 1 --step K --koef T`, render seconds from the")
p("report (MPI_Wtime). *paper*: `--schedule paper --similar color`, the paper's method; *rowtrace*:")
p("`--schedule dynamic --similar object`, rowtrace's defaults. Gains are T_ref / T - 1, as the")
p("paper's (+82 % over serial means serial took 1.82 times as long).")
p("")
p("| size | method | serial s (1 proc, step 1) | at the paper's best (procs, step, koef) | s | over serial | over no interp. | fastest here | s | over serial | paper: serial s | paper: over serial | paper: over no interp. |")
p("| --- | --- | ---: | --- | ---: | ---: | ---: | --- | ---: | ---: | ---: | ---: | ---: |")
for size, ref in paper.items():
    if size not in grid:
        continue
    for method in methods:
        serial = find(size, method, 1, 1)
        best_cfg = find(size, method, ref["procs"], ref["step"], ref["koef"])
        nointerp = find(size, method, ref["procs"], 1)
        mine = [r for r in rows if r["size"] == size and r["method"] == method]
        fastest = min(mine, key=lambda r: r["seconds"])
        star = lambda r: "*" if r["oversubscribed"] else ""
        p("| %s | %s | %.3f | %d%s, %d, %d | %s | %s | %s | %d%s, step %d%s | %.3f | %s | %.1f | +%d %% | +%d %% |" % (
            size, method, serial["seconds"], ref["procs"], "*" if ref["procs"] > cores else "", ref["step"],
            ref["koef"], "%.3f" % best_cfg["seconds"] if best_cfg else "n/a",
            gain(serial["seconds"], best_cfg["seconds"] if best_cfg else 0),
            gain(nointerp["seconds"] if nointerp else 0, best_cfg["seconds"] if best_cfg else 0),
            fastest["processes"], star(fastest), fastest["step"],
            (", koef %s" % fastest["koef"]) if fastest["koef"] != "" else "", fastest["seconds"],
            gain(serial["seconds"], fastest["seconds"]), ref["serial"], ref["over_serial"], ref["over_nointerp"]))
p("")
p("Render seconds at every point (processes across; * oversubscribed):")
for size, g in grid.items():
    for method in methods:
        p("")
        p("**%s, %s**" % (size, method))
        p("")
        p("| step | koef | traced | " + " | ".join("%d%s" % (n, "*" if n > cores else "") for n in g["procs"]) + " |")
        p("| ---: | ---: | ---: | " + " | ".join("---:" for _ in g["procs"]) + " |")
        for step in g["steps"]:
            for koef in ([""] if step == 1 else g["koefs"]):
                cells = [find(size, method, n, step, koef) for n in g["procs"]]
                traced = next((c["traced_fraction"] for c in cells if c), 0)
                p("| %d | %s | %.0f %% | " % (step, koef, 100 * traced) +
                  " | ".join("%.3f" % c["seconds"] if c else "" for c in cells) + " |")
p("")
p("Figures (render time against processes, one line per step and threshold, as the paper's")
p("Fig. 1 and Fig. 2): `docs/figures/paper-fig1-600x600.png`, `docs/figures/paper-fig2-1800x1200.png`.")
open(os.path.join(out, "paper.md"), "w").write("\n".join(lines) + "\n")
print("grid done in %.0f s" % elapsed)
