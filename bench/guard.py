"""The thin-object guard's cost: the object test (guard on) against the colour test (no
guard) on whitted 1800x1200 `--aa 4 --step 4 --interp block`, alternating colour, object,
colour, object... within each run; with --baseline, an older binary's pair alternates too.
Render seconds from the reports and each process's CPU seconds (steadier on a shared
machine), medians and minima, the object/colour ratios, probe rays and traced pixels; then
`--check-lost` on `thin`. Writes OUT/guard.md.

  /usr/bin/python3 bench/guard.py BUILD [--quick] [--out DIR] [--runs N] [--threads T]
                                  [--baseline OLD/rowtrace]
"""
import os
import resource
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

TARGET = 1.1  # issue 14: the object test with its guard at most 1.1x the colour test


def guard_options(p):
    p.add_argument("--runs", type=int, default=9)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--baseline", help="another rowtrace binary, alternating with BUILD's")


a = common.arguments(__doc__.splitlines()[0], "docs/bench", "600x400 and 3 runs", guard_options)
new = a.rowtrace
runs = 3 if a.quick else a.runs
size = "600x400" if a.quick else "1800x1200"
binaries = [("baseline", os.path.abspath(a.baseline))] if a.baseline else []
binaries.append(("this build", new))
tests = {"color": ["--similar", "color"], "object": ["--similar", "object"]}
base = ["whitted", "--size", size, "--aa", "4", "--step", "4", "--interp", "block", "--threads",
        str(a.threads)]



def cpu_seconds():
    u = resource.getrusage(resource.RUSAGE_CHILDREN)
    return u.ru_utime + u.ru_stime


times = {(b, t): [] for b, _ in binaries for t in tests}
cpu = {(b, t): [] for b, _ in binaries for t in tests}
reports = {}
for _ in range(runs):
    for b, binary in binaries:
        for t, extra in tests.items():
            before = cpu_seconds()
            rep = common.render(binary, base + extra)
            cpu[(b, t)].append(cpu_seconds() - before)
            times[(b, t)].append(rep["seconds"]["render"])
            reports[(b, t)] = rep

lines = [f"## Thin-object guard cost (`bench/guard.py`)", "",
         f"{common.machine(new)}; whitted {size} `--aa 4 --step 4 --interp block --threads "
         f"{a.threads}`, {runs} runs, colour and object test alternating in each run"
         + (f" (the baseline's pair first; baseline: `{a.baseline}`)" if a.baseline else "")
         + ". *render*: the report's render "
         "seconds (wall); *CPU*: the process's user and system seconds, scene set-up included.", "",
         "| binary | measure | colour median (min) s | object median (min) s | object/colour median | "
         "min/min | median of pair ratios | probe rays | traced pixels (object) |",
         "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
verdict = {}
for b, _ in binaries:
    rep = reports[(b, "object")]
    for measure, values in (("render", times), ("CPU", cpu)):
        (mc, nc), (mo, no) = (common.median_and_min(values[(b, t)]) for t in tests)
        pairs = statistics.median(o / c for o, c in zip(values[(b, "object")], values[(b, "color")]))
        lines.append(f"| {b} | {measure} | {mc:.3f} ({nc:.3f}) | {mo:.3f} ({no:.3f}) | {mo / mc:.2f} | "
                     f"{no / nc:.2f} | {pairs:.2f} | {rep['probe_rays']:,} | {rep['traced_pixels']:,} |")
        verdict[measure] = mo / mc

thin = common.render(new, ["thin", "--aa", "4", "--step", "4", "--interp", "block", "--check-lost"])
lines += ["", f"Target: object/colour <= {TARGET} (medians, this build): "
          + "; ".join(f"{m} {v:.2f}, " + ("met" if v <= TARGET else "**missed**") for m, v in verdict.items())
          + ". Where the machine is loaded, the CPU seconds are the steadier figure.",
          f"`thin` 600x600 `--aa 4 --step 4 --interp block --check-lost`: {thin['lost_objects']} of "
          f"{thin['objects_seen']} objects lost.", ""]
open(os.path.join(a.out, "guard.md"), "w").write("\n".join(lines))
print("\n".join(lines))
sys.exit(0 if thin["lost_objects"] == 0 else 1)
