#!/usr/bin/python3
"""Quality against ground truth: PSNR, SSIM and render time of uniform, interpolated and
adaptive sampling against a 256-samples-per-pixel reference of each scene, plus the
adaptive-depth and thin-object checks. Run by bench/quality.sh; see its header."""
import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile

SCENES = [  # name, scene argument, width, height
    ("whitted", "whitted", 1800, 1200),
    ("teapot-3", "scenes/spd/teapot-3.nff", 1200, 1200),
    ("balls-4", "scenes/spd/balls-4.nff", 1200, 1200),
]
# label, family, arguments
SETTINGS = [
    ("--aa 1", "uniform", ["--aa", "1"]),
    ("--aa 4", "uniform", ["--aa", "4"]),
    ("--aa 9", "uniform", ["--aa", "9"]),
    ("--aa 16", "uniform", ["--aa", "16"]),
    ("--aa 64", "uniform", ["--aa", "64"]),
    ("--aa 4 --step 3", "interpolated", ["--aa", "4", "--step", "3"]),
    ("--aa 4 --step 4 --interp block", "interpolated", ["--aa", "4", "--step", "4", "--interp", "block"]),
    ("--aa 16 --step 3", "interpolated", ["--aa", "16", "--step", "3"]),
    ("--aa 4 --step 8 --interp bisect", "interpolated", ["--aa", "4", "--step", "8", "--interp", "bisect"]),
    ("--aa-max 4", "adaptive", ["--aa-max", "4"]),
    ("--aa-max 9 --aa-threshold 8", "adaptive", ["--aa-max", "9", "--aa-threshold", "8"]),
    ("--aa-max 16 --aa-threshold 8", "adaptive", ["--aa-max", "16", "--aa-threshold", "8"]),
    ("--aa-max 16", "adaptive", ["--aa-max", "16"]),
    ("--aa-max 16 --aa-threshold 1", "adaptive", ["--aa-max", "16", "--aa-threshold", "1"]),
    ("--aa-max 16 --aa-min 4", "adaptive", ["--aa-max", "16", "--aa-min", "4"]),
    ("--aa-max 64", "adaptive", ["--aa-max", "64"]),
    ("--aa-max 4 --step 3", "adaptive+interpolated", ["--aa-max", "4", "--step", "3"]),
    ("--aa-max 4 --step 5 --similar color", "adaptive+interpolated",
     ["--aa-max", "4", "--step", "5", "--similar", "color"]),
    ("--aa-max 4 --step 16 --interp bisect --similar color", "adaptive+interpolated",
     ["--aa-max", "4", "--step", "16", "--interp", "bisect", "--similar", "color"]),
    ("--aa-max 16 --step 3", "adaptive+interpolated", ["--aa-max", "16", "--step", "3"]),
    ("--aa-max 16 --step 4 --interp block", "adaptive+interpolated",
     ["--aa-max", "16", "--step", "4", "--interp", "block"]),
]
DEFAULT_ADAPTIVE = "--aa-max 16"
BASELINE = "--aa 4"
EQUAL_QUALITY = 0.3  # the most time, against --aa 4's, for --aa 4's PSNR


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode < 0:  # killed by a signal from outside (a shared machine): once more
        print("quality: %s was killed (signal %d); running it again" % (" ".join(cmd), -r.returncode), file=sys.stderr)
        r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit("quality: %s failed (exit %d): %s" % (" ".join(cmd), r.returncode, r.stderr.strip()))
    return r.stdout


class Bench:
    def __init__(self, rowtrace, tmp):
        self.rowtrace = rowtrace
        self.tmp = tmp

    def render(self, scene, size, args, image=None):
        """The render's report, with "cpu": the process's user and system seconds."""
        report = os.path.join(self.tmp, "report.json")
        out = ["-o", image] if image else ["--no-image"]
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        run([self.rowtrace, "render", scene, "--size", size, "-q", "--report", report] + out + args)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        with open(report) as f:
            rep = json.load(f)
        rep["cpu"] = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
        return rep

    def compare(self, ref, image):
        j = json.loads(run([self.rowtrace, "compare", ref, image, "--json"]))
        return (float("inf") if j["psnr"] is None else j["psnr"]), j["ssim"]


def reference(bench, name, scene, size, outdir):
    path = os.path.join(outdir, "ref-%s-%s.png" % (name, size))
    if not os.path.exists(path):
        print("quality: rendering the 256-spp reference %s (cached for later runs)" % path, file=sys.stderr)
        tmp = path + ".tmp.png"
        bench.render(scene, size, ["--aa", "256", "--min-weight", "0"], image=tmp)
        os.replace(tmp, path)
    return path


def measure_scene(bench, name, scene, size, ref, runs):
    """Every setting once with its image (quality), then runs - 1 more rounds of all
    settings in turn without (time): A B C ... A B C ..."""
    rows = {}
    image = os.path.join(bench.tmp, "test.png")
    for label, family, args in SETTINGS:
        rep = bench.render(scene, size, args, image=image)
        psnr, ssim = bench.compare(ref, image)
        rows[label] = {"family": family, "psnr": psnr, "ssim": ssim, "times": [rep["seconds"]["render"]],
                       "spp": rep["primary_samples"] / rep["pixels"], "rays": rep["rays"],
                       "histogram": rep.get("samples_histogram", {})}
    for _ in range(runs - 1):
        for label, _, args in SETTINGS:
            rows[label]["times"].append(bench.render(scene, size, args)["seconds"]["render"])
    base = statistics.median(rows["--aa 4"]["times"])
    for r in rows.values():
        r["median"] = statistics.median(r["times"])
        r["min"] = min(r["times"])
        r["ratio"] = r["median"] / base
    return rows


def equal_quality_setting(rows):
    """The fastest setting of the sweep at or above --aa 4's PSNR."""
    goal = rows[BASELINE]["psnr"]
    return min((r["ratio"], label) for label, r in rows.items() if label != BASELINE and r["psnr"] >= goal)[1]


def measure_targets(bench, scene, size, rows, runs):
    """The settings the targets compare, again by themselves: --aa 4, the default adaptive
    setting and the sweep's fastest at --aa 4's quality, alternating A B C A B C ... for
    `runs` runs. In the long sweep other settings run between any two of them, while the
    machine's speed drifts; here they run side by side, and often enough for a median."""
    labels = list(dict.fromkeys([BASELINE, DEFAULT_ADAPTIVE, equal_quality_setting(rows)]))  # once each
    args = {label: a for label, _, a in SETTINGS}
    times = {label: [] for label in labels}
    cpus = {label: [] for label in labels}
    for _ in range(runs):
        for label in labels:
            rep = bench.render(scene, size, args[label])
            times[label].append(rep["seconds"]["render"])
            cpus[label].append(rep["cpu"])
    out = {}
    for label in labels:
        t, c, base = times[label], cpus[label], times[BASELINE]
        out[label] = {"times": t, "cpus": c, "median": statistics.median(t), "min": min(t),
                      "ratio": statistics.median(t) / statistics.median(base),
                      "min_ratio": min(t) / min(base),
                      "pair_ratio": statistics.median(x / y for x, y in zip(t, base)),
                      "cpu_ratio": statistics.median(c) / statistics.median(cpus[BASELINE])}
    return out


def measure_depth(bench, runs):
    size = "1800x1200"
    cases = [("--depth 5 --min-weight 0", ["--depth", "5", "--min-weight", "0"]),
             ("--depth 5", ["--depth", "5"]), ("--depth 30", ["--depth", "30"]),
             ("--depth 30 --min-weight 0.02", ["--depth", "30", "--min-weight", "0.02"])]
    rows = {label: {"times": []} for label, _ in cases}
    images = {}
    for i in range(runs):
        for label, args in cases:
            img = os.path.join(bench.tmp, "depth%d.png" % len(images)) if i == 0 else None
            rep = bench.render("imbalance", size, ["--aa", "4"] + args, image=img)
            if img:
                images[label] = img
            rows[label]["times"].append(rep["seconds"]["render"])
            rows[label]["rays"] = rep["rays"]
    for label, r in rows.items():
        r["median"] = statistics.median(r["times"])
        r["min"] = min(r["times"])
        r["psnr"] = bench.compare(images["--depth 5 --min-weight 0"], images[label])[0] if label.startswith(
            "--depth 5") else None
    return rows


def measure_thin(bench):
    rows = []
    for args in (["--aa-max", "16"], ["--aa-max", "16", "--step", "3"],
                 ["--aa-max", "16", "--step", "4", "--interp", "block"],
                 ["--aa-max", "16", "--step", "16", "--interp", "bisect"]):
        rep = bench.render("thin", "600x600", args + ["--check-lost"])
        rows.append((" ".join(args), rep["lost_objects"], rep["objects_seen"]))
    return rows


def fmt_psnr(p):
    return "identical" if p == float("inf") else "%.2f dB" % p


def scene_table(name, size, rows, runs):
    lines = ["### %s %s" % (name, size), "",
             "| setting | PSNR vs 256 spp | SSIM | primary rays / pixel | render s (median, min of %d) | time vs `--aa 4` |"
             % runs, "| --- | ---: | ---: | ---: | ---: | ---: |"]
    for label, _, _ in SETTINGS:
        r = rows[label]
        lines.append("| `%s` | %s | %.5f | %.2f | %.3f, %.3f | %.2f |" % (
            label, fmt_psnr(r["psnr"]), r["ssim"], r["spp"], r["median"], r["min"], r["ratio"]))
    h = rows[DEFAULT_ADAPTIVE]["histogram"]
    lines += ["", "`%s` samples histogram (traced pixels): %s" % (
        DEFAULT_ADAPTIVE, ", ".join("%s: %d" % (k, v) for k, v in h.items())), ""]
    return lines


def targets(all_rows, all_pairs, runs):
    """The equal-time and equal-quality verdicts, on the medians of the target runs; their
    minima, the median of each run's own ratio and the CPU seconds' ratio beside them."""
    def ratios(p):
        return "%.2f | %.2f | %.2f | %.2f" % (p["ratio"], p["min_ratio"], p["pair_ratio"], p["cpu_ratio"])
    times = "time vs `--aa 4`: median | min/min | per run | CPU"
    lines = ["Times from %d further runs of these settings alone, alternating with `--aa 4` (A B C A B C ...)." % runs,
             "The verdict takes the medians' ratio.", "",
             "| scene | equal time: `%s`, %s | its PSNR | `--aa 16` PSNR - 0.5 | met |" % (DEFAULT_ADAPTIVE, times),
             "| --- | ---: | ---: | ---: | ---: | ---: | ---: | --- |"]
    for name, rows in all_rows.items():
        a, u16, p = rows[DEFAULT_ADAPTIVE], rows["--aa 16"], all_pairs[name][DEFAULT_ADAPTIVE]
        met = p["ratio"] <= 1.0 and a["psnr"] >= u16["psnr"] - 0.5
        lines.append("| %s | %s | %s | %.2f dB | %s |" % (name, ratios(p), fmt_psnr(a["psnr"]), u16["psnr"] - 0.5,
                                                           "yes" if met else "no"))
    lines += ["", "| scene | equal quality: fastest setting of the sweep at or above `--aa 4`'s PSNR | its PSNR | %s | met (<= %.1f) |"
              % (times, EQUAL_QUALITY), "| --- | --- | ---: | ---: | ---: | ---: | ---: | --- |"]
    for name, rows in all_rows.items():
        label = equal_quality_setting(rows)
        p = all_pairs[name][label]
        lines.append("| %s | `%s` | %s | %s | %s |" % (name, label, fmt_psnr(rows[label]["psnr"]), ratios(p),
                                                        "yes" if p["ratio"] <= EQUAL_QUALITY else "no"))
    return lines


def place_labels(fig, ax, points):
    """Labels each (x, y, text, colour) point where its text overlaps no other label, no marker and
    no edge of the axes: beside the point if it is free, else moved up or down (or to the
    left) by steps, with a line back to its point."""
    renderer = fig.canvas.get_renderer()
    frame = ax.get_window_extent(renderer)
    markers = []
    for x, y, _, _ in points:
        px, py = ax.transData.transform((x, y))
        markers.append((px - 4, py - 4, px + 4, py + 4))
    if ax.get_legend():
        legend = ax.get_legend().get_window_extent(renderer)
        markers.append((legend.x0, legend.y0, legend.x1, legend.y1))

    def free(box, placed):
        if box.x0 < frame.x0 or box.x1 > frame.x1 or box.y0 < frame.y0 or box.y1 > frame.y1:
            return False
        for x0, y0, x1, y1 in placed + markers:
            if box.x0 < x1 and x0 < box.x1 and box.y0 < y1 and y0 < box.y1:
                return False
        return True

    placed = []
    candidates = [(3, 2), (-3, 2), (3, -2), (-3, -2)] + [
        (dx, dy) for step in range(1, 12) for dy in (7 * step, -7 * step) for dx in (3, -3)]
    for x, y, text, colour in sorted(points):
        best = None
        for dx, dy in candidates:
            ann = ax.annotate(text, (x, y), fontsize=7, color=colour, xytext=(dx, dy), textcoords="offset points",
                              ha="left" if dx > 0 else "right", va="bottom" if dy >= 0 else "top")
            box = ann.get_window_extent(renderer)
            if free(box, placed):
                best = (ann, box, (dx, dy))
                break
            ann.remove()
        if best is None:  # nowhere free: beside the point, overlapping
            ann = ax.annotate(text, (x, y), fontsize=7, color=colour, xytext=(3, 2), textcoords="offset points")
            best = (ann, ann.get_window_extent(renderer), (3, 2))
        ann, box, offset = best
        if abs(offset[1]) > 2:  # moved off its point: drawn again, with a line back to it
            ann.remove()
            ann = ax.annotate(text, (x, y), fontsize=7, color=colour, xytext=offset, textcoords="offset points",
                              ha="left" if offset[0] > 0 else "right", va="bottom" if offset[1] >= 0 else "top",
                              arrowprops=dict(arrowstyle="-", lw=0.4, color="0.5", shrinkA=0, shrinkB=3))
        placed.append((box.x0 - 1, box.y0 - 1, box.x1 + 1, box.y1 + 1))


def plot(name, size, rows, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    # Each point carries its setting's number; the key beside the axes names them. Whole
    # labels at the points overlapped wherever settings cost and score alike.
    fig, (ax, key) = plt.subplots(1, 2, figsize=(10, 5.2), gridspec_kw={"width_ratios": [2.3, 1]})
    styles = {"uniform": ("o-", "tab:blue"), "interpolated": ("s", "tab:orange"), "adaptive": ("^", "tab:green"),
              "adaptive+interpolated": ("D", "tab:red")}
    number = {label: i + 1 for i, label in enumerate(rows)}
    labelled = []
    for family, (marker, colour) in styles.items():
        pts = [(r["median"], r["psnr"], label) for label, r in rows.items() if r["family"] == family]
        if not pts:
            continue
        pts.sort()
        ax.plot([p[0] for p in pts], [p[1] for p in pts], marker, color=colour, label=family, markersize=5)
        labelled += [(t, q, str(number[label]), colour) for t, q, label in pts]
    ax.set_xscale("log")
    ax.set_xlabel("render seconds (median)")
    ax.set_ylabel("PSNR against 256 spp (dB)")
    ax.set_title("%s %s: quality against time" % (name, size))
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8, loc="lower right")
    x0, x1 = ax.get_xlim()
    ax.set_xlim(x0 / 1.3, x1 * 1.3)
    key.axis("off")
    colours = {family: colour for family, (_, colour) in styles.items()}
    for i, (label, r) in enumerate(rows.items()):
        key.text(0, 1 - i / max(len(rows), 24), "%2d  %s" % (number[label], label.replace("--", "")), fontsize=7,
                 color=colours.get(r["family"], "black"), va="top", family="monospace", transform=key.transAxes)
    fig.tight_layout()
    place_labels(fig, ax, labelled)
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--build", default="build")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--target-runs", type=int, default=7, help="runs of the settings the targets compare")
    ap.add_argument("--scale", type=float, default=1.0, help="image sides times this (the issue's sizes at 1)")
    ap.add_argument("--scenes", default=",".join(s[0] for s in SCENES))
    ap.add_argument("--out", default="docs/bench")
    ap.add_argument("--cache", default="out/quality")
    ap.add_argument("--replot", metavar="JSON", help="only redraw the plots from a quality.json this script wrote")
    a = ap.parse_args()
    if a.replot:
        with open(a.replot) as f:
            saved = json.load(f)
        for name, scene, w, h in SCENES:
            if name in saved["scenes"]:
                size = saved.get("sizes", {}).get(name, "%dx%d" % (round(w * a.scale), round(h * a.scale)))
                plot(name, size, saved["scenes"][name], os.path.join(a.out, "quality-%s.png" % name))
        return
    rowtrace = os.path.join(a.build, "rowtrace")
    os.makedirs(a.out, exist_ok=True)
    os.makedirs(a.cache, exist_ok=True)
    machine = subprocess.run(["bash", "-c", "source bench/lib.sh; ROWTRACE=%s bench_machine" % rowtrace],
                             capture_output=True, text=True).stdout.strip()
    with tempfile.TemporaryDirectory() as tmp:
        bench = Bench(rowtrace, tmp)
        all_rows, all_pairs, sizes, md = {}, {}, {}, []
        for name, scene, w, h in SCENES:
            if name not in a.scenes.split(","):
                continue
            size = "%dx%d" % (round(w * a.scale), round(h * a.scale))
            ref = reference(bench, name, scene, size, a.cache)
            rows = measure_scene(bench, name, scene, size, ref, a.runs)
            all_rows[name] = rows
            sizes[name] = size
            all_pairs[name] = measure_targets(bench, scene, size, rows, a.target_runs)
            md += scene_table(name, size, rows, a.runs)
            plot(name, size, rows, os.path.join(a.out, "quality-%s.png" % name))
            md.append("![%s](quality-%s.png)" % (name, name))
            md.append("")
        depth = measure_depth(bench, a.target_runs)
        thin = measure_thin(bench)
    d5 = depth["--depth 5"]["median"]
    head = ["## Quality against ground truth (`bench/quality.sh`)", "",
            "Each setting's image against a 256-samples-per-pixel reference of its scene (`--aa 256 --min-weight 0`,",
            "cached under `out/quality/`), by `rowtrace compare`; render seconds are medians of %d runs, the settings"
            % a.runs,
            "taken in turn in each run (A B C ... A B C ...). Machine: %s." % machine, "",
            "### Targets", ""] + targets(all_rows, all_pairs, a.target_runs) + [
            "", "### Adaptive depth: imbalance 1800x1200 `--aa 4`", "",
            "| setting | render s (median, min of %d) | vs `--depth 5` | rays | PSNR vs no cut-off |" % a.target_runs,
            "| --- | ---: | ---: | ---: | ---: |"]
    for label, r in depth.items():
        head.append("| `%s` | %.3f, %.3f | %.2f | %d | %s |" % (label, r["median"], r["min"], r["median"] / d5, r["rays"],
                                                             fmt_psnr(r["psnr"]) if r["psnr"] is not None else ""))
    head += ["", "### Thin objects at the adaptive defaults (`thin` 600x600, `--check-lost`)", "",
             "| setting | lost objects | objects seen |", "| --- | ---: | ---: |"]
    head += ["| `%s` | %d | %d |" % t for t in thin]
    head += ["", "### Per scene", ""]
    with open(os.path.join(a.out, "quality.md"), "w") as f:
        f.write("\n".join(head + md) + "\n")
    with open(os.path.join(a.out, "quality.json"), "w") as f:
        json.dump({"scenes": all_rows, "sizes": sizes, "targets": all_pairs, "depth": depth, "thin": thin}, f, indent=1)
    print("wrote %s/quality.md" % a.out, file=sys.stderr)


if __name__ == "__main__":
    main()
