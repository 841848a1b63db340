"""docs/bench/load.md and load.png from bench/load.sh's results (one CSV line a render)."""
import csv
import json
import math
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

results, runs, machine, md_path, png_path = sys.argv[1:6]
rows = list(csv.DictReader(open(results)))
CONFIGS = {"1p2t": "one process, 2 threads", "1p1t": "one process, `--threads 1`",
           "np2t1": "`mpirun -np 2 --threads 1`"}
NAMES = {"new": "this build", "base": "baseline"}


def values(binary, config, n, field):
    out = [float(r[field]) for r in rows
           if r["binary"] == binary and r["config"] == config and int(r["triangles"]) == n and r[field] != ""]
    return [v for v in out if not math.isnan(v)]


def med(binary, config, n, field):
    v = values(binary, config, n, field)
    return statistics.median(v) if v else float("nan")


def cell(binary, config, n, field, fmt="%.2f"):
    v = values(binary, config, n, field)
    if not v:
        return "-"
    return (fmt + " (" + fmt + ")") % (statistics.median(v), min(v)) if len(v) > 1 else fmt % v[0]


sizes = sorted({int(r["triangles"]) for r in rows})
binaries = [b for b in ("new", "base") if any(r["binary"] == b for r in rows)]
out = []
say = out.append
say("## Loading big meshes: time to first pixel")
say("")
say("Machine: %s. `bench/load.sh`: displaced spheres (vertices and faces only, made by "
    "`displaced_sphere`, deleted afterwards), each loaded and rendered at 800x600 `--aa 4`; "
    "*load* is the report's `seconds.load` (start to BVH built), split into *parse* (rank 0 "
    "reads and parses the file, and hashes the scene), *broadcast* (rank 0 encodes and sends the "
    "loaded scene; the others decode and check it while rank 0 builds) and *build* (rank 0's "
    "BVH; under mpirun the load also waits for the other ranks' builds); *peak MB*: the process's peak resident set (`/usr/bin/time`; under "
    "mpirun rank 0's, from its report). %s runs of each, alternating between the binaries and "
    "configurations; median (minimum) where there are several. The *baseline* is the binary "
    "before this loader (tinyobjloader, the text sent to every rank), rerun in the same session."
    % (machine, runs))
say("")
say("| triangles | MB | binary | run | load s | parse s | broadcast s | build s | render s | peak MB |")
say("| ---: | ---: | --- | --- | ---: | ---: | ---: | ---: | ---: | ---: |")
for n in sizes:
    mb = next(int(r["bytes"]) for r in rows if int(r["triangles"]) == n) / 1e6
    for b in binaries:
        for c in CONFIGS:
            if not values(b, c, n, "load"):
                continue
            say("| %.0fM | %.0f | %s | %s | %s | %s | %s | %s | %s | %s |" % (
                n / 1e6, mb, NAMES[b], CONFIGS[c], cell(b, c, n, "load"), cell(b, c, n, "parse"),
                cell(b, c, n, "broadcast", "%.3f"), cell(b, c, n, "build"), cell(b, c, n, "render", "%.3f"),
                cell(b, c, n, "peak_mb", "%.0f")))
say("")
say("![load time against triangle count](bench/load.png)")
say("")

# The targets, on the medians.
checks = []
if 3000000 in sizes:
    single = med("new", "1p2t", 3000000, "load")
    checks.append(("3M, one process, 2 threads: load <= 1.5 s", "%.2f s" % single, single <= 1.5))
    peak = med("new", "1p2t", 3000000, "peak_mb")
    checks.append(("3M, one process, 2 threads: peak memory <= 500 MB", "%.0f MB" % peak, peak <= 500))
    ratio = med("new", "np2t1", 3000000, "load") / single
    checks.append(("3M, `mpirun -np 2 --threads 1` load <= 1.3x one process", "%.2fx" % ratio, ratio <= 1.3))
    if "base" in binaries:
        base = med("base", "1p2t", 3000000, "load")
        checks.append(("3M, one process: load against the baseline", "%.2f s against %.2f s: %.1fx faster"
                       % (single, base, base / single), True))
if 10000000 in sizes:
    ten = med("new", "1p2t", 10000000, "load")
    checks.append(("10M: load <= 5 s", "%.2f s" % ten, ten <= 5))
    peak = med("new", "1p2t", 10000000, "peak_mb")
    checks.append(("10M: within 24 GiB", "%.0f MB" % peak, peak <= 24 * 1024 ** 3 / 1e6))
if 1000000 in sizes and len(sizes) > 1:
    per = {n: med("new", "1p2t", n, "load") / n for n in sizes}
    worst = max(abs(per[n] / per[1000000] - 1) for n in sizes)
    checks.append(("load linear in triangles within 20 %%, 1M to %.0fM (seconds per triangle against 1M's)"
                   % (sizes[-1] / 1e6), ", ".join("%.0fM %.2f" % (n / 1e6, per[n] / per[1000000]) for n in sizes),
                   worst <= 0.2))
say("Targets (issue 18), on the medians above:")
say("")
say("| target | measured | met |")
say("| --- | --- | --- |")
for what, got, ok in checks:
    say("| %s | %s | %s |" % (what, got, "yes" if ok else "**no**"))
say("")
say("**BVH build quality** (`src/accel/accel.cpp`) is chosen by primitive count: Embree's "
    "high-quality build (spatial splits) up to 200k, medium to 500k, low (Morton codes, a "
    "two-level scene, compact leaves that keep triangles by index) above. The switch was measured once on these spheres, through a "
    "temporary switch between medium and low, three alternating runs each (build seconds; "
    "render seconds at 800x600): 300k triangles, build 0.03-0.11 low against 0.07-0.15 "
    "medium, render at `--aa 36` 0.48-0.71 against 0.58-0.70; 1M, build 0.09-0.14 against "
    "0.28-0.77, render at `--aa 36` 0.56-0.84 against 0.52-1.22 (minima 0.555 against 0.517: "
    "low traces up to about 7 % slower); 3M, build 0.38-0.86 against 1.44-2.27, render at "
    "`--aa 4` in the noise. The images were the same with either. Below 500k the build is a "
    "tenth of a second either way, so medium's better tree is kept; above, the low build "
    "saves more time to first pixel than the slower tracing costs unless the render is "
    "many times longer than the load. The compact layout, measured the same way, took the "
    "10M build from 5.0-5.4 s to 2.2-3.5 s and its peak memory from 1.33 to 0.93 GB, to the "
    "same image.")
say("")
if len(sys.argv) > 6:
    data = json.load(open(sys.argv[6]))
    medians = {b["run_name"]: b for b in data["benchmarks"] if b.get("aggregate_name") == "median"}
    say("The two OBJ readers by file size (`obj_import_bench`: `ImportObj` on a sphere as "
        "written, and with one statement appended that the plain reader declines and tinyobjloader ignores; median of %s "
        "repetitions, single process, whole import including triangulation):" % data["benchmarks"][0].get("repetitions", "?"))
    say("")
    say("| triangles | plain reader | tinyobjloader path | ratio |")
    say("| ---: | ---: | ---: | ---: |")
    for name in sorted((k for k in medians if k.startswith("BM_PlainReader/")), key=lambda k: int(k.split("/")[1])):
        n = name.split("/")[1]
        plain, tiny = medians[name], medians.get("BM_TinyObjLoader/" + n)
        if tiny:
            say("| %s | %.0f us | %.0f us | %.1fx |" % (n, plain["real_time"], tiny["real_time"],
                                                         tiny["real_time"] / plain["real_time"]))
    say("")
open(md_path, "w").write("\n".join(out) + "\n")

fig, ax = plt.subplots(figsize=(6.4, 4.2))
for b in binaries:
    for c, label in CONFIGS.items():
        ys = [med(b, c, n, "load") for n in sizes]
        if all(math.isnan(y) for y in ys):
            continue
        ax.plot([n / 1e6 for n in sizes], ys, marker="o", linestyle="-" if b == "new" else "--",
                label="%s, %s" % (NAMES[b], label.replace("`", "")))
if 1000000 in sizes:  # where linear growth from the 1M load would put the others
    base = med("new", "1p2t", 1000000, "load")
    ax.plot([n / 1e6 for n in sizes], [base * n / 1e6 for n in sizes], color="gray", linestyle=":",
            label="linear from this build's 1M load")
ax.set_xscale("log")
ax.set_yscale("log")
ax.set_xticks([n / 1e6 for n in sizes], ["%.0fM" % (n / 1e6) for n in sizes])
ax.set_xlabel("triangles")
ax.set_ylabel("load seconds (median, log scale)")
ax.set_title("Time to first pixel: load of a displaced-sphere OBJ")
ax.grid(True, alpha=0.3)
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(png_path, dpi=110)
print("wrote %s and %s" % (md_path, png_path), file=sys.stderr)
