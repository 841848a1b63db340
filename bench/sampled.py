"""The sampled effects (ambient occlusion, soft shadows, depth of field): quality against
ground truth, and time, rowtrace against itself and against Tachyon.

Every image is judged against its own renderer's reference of the same scene at 1024
samples a pixel (`rowtrace --aa 1024 --min-weight 0`, `tachyon-nox -aasamples 1023`),
rendered once and cached in OUT/sampled-refs/ (delete it to render them again), by
`rowtrace compare` (PSNR on the 8-bit display values). Times are render seconds (the
report's seconds.render, Tachyon's "Ray Tracing Time"), 2 threads, medians of RUNS
alternating runs (A B C ... A B C ...), their minima beside them.

1. Tachyon's own scenes with ambient occlusion and depth of field (sc98ao.dat, dnadof.dat,
   at SIZE): Tachyon at VMD's default of 12 antialiasing samples (-aasamples 11), its PSNR
   against its reference; then rowtrace's sweep, and the fastest of its settings at or above
   Tachyon's PSNR against rowtrace's reference. Target: at most 1/3 of Tachyon's time.
2. rowtrace's effects scenes (soft.json: a sphere and a quad light, occlusion and a lens;
   whitted with its point lights made sphere lights): uniform sampling against adaptive
   at equal time (target: adaptive 3 dB better), and row and block interpolation against
   the full trace at the same samples a pixel (target: at equal quality, at most 0.6 of the
   time, and no seam: no 8x8 block whose error is 6 dB past the image's mean error).
   Interpolation is tried with each similarity test: `--similar color` compares the
   pixels' noisy colours, `--similar object` those and what the pixels' rays hit
   (first-hit objects, materials, normals, the reflected rays' objects), `--similar
   surface` what they hit alone.

Writes OUT/sampled.md and OUT/sampled.json.
"""
import json
import math
import os
import re
import shutil
import statistics
import struct
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

TACHYON_SCENES = "/usr/share/doc/tachyon/examples/scenes"
REF_SPP = 1024
VMD_AA = 12  # VMD's default antialiasing samples for its Tachyon renders
ROW_SWEEP = [["--aa", "4"], ["--aa", "9"], ["--aa", "16"],
             ["--aa-max", "16", "--aa-threshold", "16"], ["--aa-max", "16", "--aa-threshold", "8"],
             ["--aa-max", "16", "--aa-threshold", "4"], ["--aa-max", "64", "--aa-threshold", "4"],
             ["--aa", "4", "--step", "2"], ["--aa", "9", "--step", "2"], ["--aa", "16", "--step", "3"],
             ["--aa-max", "16", "--aa-threshold", "8", "--step", "2"],
             ["--aa", "9", "--step", "2", "--similar", "surface"]]
UNIFORM = [["--aa", "4"], ["--aa", "16"], ["--aa", "64"]]
ADAPTIVE = [["--aa-max", "64", "--aa-threshold", t] for t in ("8", "4", "2", "1")]
INTERP = [["--step", "2"], ["--step", "3"], ["--step", "4", "--interp", "block"]]
SIMILAR = ["object", "color", "surface"]


def run(cmd, cwd=None):
    p = subprocess.run(cmd, cwd=cwd, env=common.ENV, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"sampled.py: {' '.join(cmd)} failed ({p.returncode}): {p.stderr.strip()[-400:]}")
    return p.stdout + p.stderr


class Row:
    def __init__(self, a, tmp):
        self.rowtrace, self.tmp = a.rowtrace, tmp

    def render(self, scene, size, args, image=None, cwd=None):
        report = os.path.join(self.tmp, "report.json")
        out = ["-o", image] if image else ["--no-image"]
        run([self.rowtrace, "render", scene, "--size", size, "--threads", "2", "-q", "--report", report]
            + out + args, cwd=cwd)
        with open(report) as f:
            return json.load(f)

    def compare(self, ref, image):
        j = json.loads(run([self.rowtrace, "compare", ref, image, "--json"]))
        return math.inf if j["psnr"] is None else j["psnr"]


def tachyon_render(tachyon, scene, size, aa, image):
    w, h = size.split("x")
    log = run([tachyon, scene, "-res", w, h, "-aasamples", str(aa), "-numthreads", "2", "-format", "PPM",
               "-o", image], cwd=TACHYON_SCENES)
    m = re.search(r"Ray Tracing Time:\s*([0-9.]+)", log)
    return float(m.group(1))


def read_pfm(path):
    """Width, height and the display values (sRGB, 0..255 floats) of a PFM image."""
    with open(path, "rb") as f:
        data = f.read()
    header, dims, scale, rest = data.split(b"\n", 3)
    w, h = map(int, dims.split())
    little = float(scale) < 0
    floats = struct.unpack(("<" if little else ">") + "%df" % (w * h * 3), rest[:w * h * 12])

    def display(v):
        v = min(max(v, 0.0), 1.0)
        return 255 * (v * 12.92 if v <= 0.0031308 else 1.055 * v ** (1 / 2.4) - 0.055)
    rows = [floats[(h - 1 - y) * w * 3:(h - y) * w * 3] for y in range(h)]  # PFM is bottom-up
    return w, h, [[display(v) for v in row] for row in rows]


def seams(ref, image):
    """The image's mean squared error against the reference, and the 8x8 blocks whose own
    mean squared error is more than 4 times it (6 dB past the mean)."""
    w, h, a = read_pfm(ref)
    _, _, b = read_pfm(image)
    total, blocks, worst = 0.0, [], 0.0
    for by in range(0, h - 7, 8):
        for bx in range(0, w - 7, 8):
            s = 0.0
            for y in range(by, by + 8):
                ra, rb = a[y], b[y]
                for i in range(bx * 3, (bx + 8) * 3):
                    d = ra[i] - rb[i]
                    s += d * d
            blocks.append(s / 192)
    total = statistics.mean(blocks)
    over = sum(1 for e in blocks if e > 4 * total)
    worst = max(blocks) / total if total > 0 else 0
    return total, over, len(blocks), 10 * math.log10(worst) if worst > 0 else 0


def timed_rounds(jobs, runs):
    """jobs: label -> function returning seconds; `runs` rounds A B C ... A B C ...."""
    times = {label: [] for label in jobs}
    for _ in range(runs):
        for label, job in jobs.items():
            times[label].append(job())
    return {label: (statistics.median(t), min(t)) for label, t in times.items()}


def label_of(args):
    return " ".join(args)


def against_tachyon(a, row, tachyon, refs, scene, size, runs, out):
    name = scene[:-4]
    t_ref = os.path.join(refs, f"tachyon-{name}-{size}.ppm")
    r_ref = os.path.join(refs, f"rowtrace-{name}-{size}.png")
    if not os.path.exists(t_ref):
        print(f"sampled: Tachyon's {REF_SPP}-sample reference of {scene} (cached)", file=sys.stderr)
        tachyon_render(tachyon, scene, size, REF_SPP - 1, t_ref + ".tmp.ppm")
        os.replace(t_ref + ".tmp.ppm", t_ref)
    if not os.path.exists(r_ref):
        print(f"sampled: rowtrace's {REF_SPP}-sample reference of {scene} (cached)", file=sys.stderr)
        row.render(scene, size, ["--aa", str(REF_SPP), "--min-weight", "0"], image=r_ref + ".tmp.png",
                   cwd=TACHYON_SCENES)
        os.replace(r_ref + ".tmp.png", r_ref)
    t_img = os.path.join(row.tmp, "t.ppm")
    tachyon_render(tachyon, scene, size, VMD_AA - 1, t_img)
    t_psnr = row.compare(t_ref, t_img)
    sweep = []
    for args in ROW_SWEEP:
        img = os.path.join(row.tmp, "r.png")
        row.render(scene, size, args, image=img, cwd=TACHYON_SCENES)
        sweep.append((label_of(args), args, row.compare(r_ref, img)))
    good = [s for s in sweep if s[2] >= t_psnr]
    jobs = {"tachyon": lambda: tachyon_render(tachyon, scene, size, VMD_AA - 1, t_img)}
    for label, args, _ in sweep:
        jobs[label] = (lambda args=args: row.render(scene, size, args, cwd=TACHYON_SCENES)["seconds"]["render"])
    times = timed_rounds(jobs, runs)
    best = min(good, key=lambda s: times[s[0]][0]) if good else None
    return {"scene": scene, "size": size, "tachyon_psnr": t_psnr, "tachyon": times["tachyon"],
            "sweep": [{"setting": l, "psnr": p, "time": times[l]} for l, _, p in sweep],
            "best": best[0] if best else None,
            "ratio": times[best[0]][0] / times["tachyon"][0] if best else None}


def whitted_sphere_lights(path):
    with open("scenes/whitted.json") as f:
        s = json.load(f)
    for light in s["lights"]:
        light["radius"] = 1.5
        light["samples"] = 16
    s["name"] = "whitted-sphere-lights"
    with open(path, "w") as f:
        json.dump(s, f)
    return path


def own_scene(row, refs, name, scene, size, runs):
    ref = os.path.join(refs, f"rowtrace-{name}-{size}.pfm")
    if not os.path.exists(ref):
        print(f"sampled: the {REF_SPP}-sample reference of {name} (cached)", file=sys.stderr)
        row.render(scene, size, ["--aa", str(REF_SPP), "--min-weight", "0"], image=ref + ".tmp.pfm")
        os.replace(ref + ".tmp.pfm", ref)
    settings = [a for a in UNIFORM] + [a for a in ADAPTIVE]
    for base in (["--aa", "16"],):
        for interp in INTERP:
            for sim in SIMILAR:
                settings.append(base + interp + ["--similar", sim])
    results = {}
    for args in settings:
        img = os.path.join(row.tmp, "img.pfm")
        rep = row.render(scene, size, args, image=img)
        mse, over, nblocks, worst_db = seams(ref, img)
        results[label_of(args)] = {"psnr": row.compare(ref, img), "mse": mse, "seam_blocks": over,
                                   "blocks": nblocks, "worst_block_db": worst_db,
                                   "traced": rep["traced_pixels"] / rep["pixels"],
                                   "rays": rep["rays"]}
    jobs = {label_of(args): (lambda args=args: row.render(scene, size, args)["seconds"]["render"])
            for args in settings}
    for label, t in timed_rounds(jobs, runs).items():
        results[label]["time"] = t
    return {"scene": name, "size": size, "settings": results}


def fmt(p):
    return "identical" if p == math.inf else "%.2f dB" % p


def report(a, machine, peers, own, runs):
    lines = ["## Sampled effects (`bench/sampled.sh`)", "",
             f"Each image against its own renderer's {REF_SPP}-samples-a-pixel reference, by PSNR on 8-bit "
             f"display values; render seconds, 2 threads, median (min) of {runs} alternating runs. {machine}.", ""]
    lines += ["### Against Tachyon: time to Tachyon's PSNR at VMD's 12 samples", "",
              "| scene | Tachyon `-aasamples 11`: PSNR, s | rowtrace's fastest at that PSNR | its PSNR | its s | "
              "time vs Tachyon | met (<= 1/3) |", "| --- | ---: | --- | ---: | ---: | ---: | --- |"]
    for p in peers:
        best = next((s for s in p["sweep"] if s["setting"] == p["best"]), None)
        lines.append("| %s %s | %s, %.2f (%.2f) | %s | %s | %.2f (%.2f) | %s | %s |" % (
            p["scene"], p["size"], fmt(p["tachyon_psnr"]), *p["tachyon"],
            f"`{p['best']}`" if best else "none of the sweep",
            fmt(best["psnr"]) if best else "", *(best["time"] if best else (math.nan, math.nan)),
            "%.2f" % p["ratio"] if best else "", "yes" if best and p["ratio"] <= 1 / 3 else "no"))
    for p in peers:
        lines += ["", f"{p['scene']} {p['size']}, rowtrace's sweep:", "", "| setting | PSNR | s |", "| --- | ---: | ---: |"]
        for s in p["sweep"]:
            lines.append("| `%s` | %s | %.3f (%.3f) |" % (s["setting"], fmt(s["psnr"]), *s["time"]))
    for o in own:
        r = o["settings"]
        lines += ["", f"### {o['scene']} {o['size']}", "",
                  "| setting | PSNR | s | traced pixels | 8x8 blocks 6 dB past the mean error | worst block |",
                  "| --- | ---: | ---: | ---: | ---: | ---: |"]
        for label, v in r.items():
            lines.append("| `%s` | %s | %.3f (%.3f) | %.0f %% | %d of %d | %+.1f dB |" % (
                label, fmt(v["psnr"]), *v["time"], 100 * v["traced"], v["seam_blocks"], v["blocks"],
                v["worst_block_db"]))
        # Equal time: each uniform setting against the adaptive setting nearest its time.
        lines += ["", "Adaptive at equal time (the adaptive setting whose time is nearest each uniform one's):", ""]
        for u in UNIFORM:
            ul = label_of(u)
            al = min((label_of(x) for x in ADAPTIVE), key=lambda l: abs(r[l]["time"][0] - r[ul]["time"][0]))
            lines.append("- `%s` %s in %.3f s; `%s` %s in %.3f s: %+.2f dB (target >= +3 dB)" % (
                ul, fmt(r[ul]["psnr"]), r[ul]["time"][0], al, fmt(r[al]["psnr"]), r[al]["time"][0],
                r[al]["psnr"] - r[ul]["psnr"]))
        full = r["--aa 16"]
        lines += ["", "Interpolation against the full trace at `--aa 16` (target: at its quality, <= 0.6 of its time). "
                  "The full trace's own image has as many 8x8 blocks 6 dB past its mean error as the interpolated "
                  "ones (the noise is uneven, and worst at edges): the seam column says what interpolation adds "
                  "against that.", ""]
        for label, v in r.items():
            if "--step" in label:
                lines.append("- `%s`: %.2f of the time, %+.2f dB" % (label, v["time"][0] / full["time"][0],
                                                                   v["psnr"] - full["psnr"]))
    return "\n".join(lines) + "\n"


def main():
    a = common.arguments(__doc__.splitlines()[0], "docs/bench", add_options=lambda p: (
        p.add_argument("--runs", type=int, default=3),
        p.add_argument("--size", default="256x256", help="Tachyon's scenes' size (default %(default)s)"),
        p.add_argument("--from-json", help="write sampled.md again from this sampled.json, rendering nothing")))
    runs = 2 if a.quick else a.runs
    if a.from_json:
        with open(a.from_json) as f:
            data = json.load(f)
        text = report(a, common.machine(a.rowtrace), data["peers"], data["own"], data.get("runs", runs))
        with open(os.path.join(a.out, "sampled.md"), "w") as f:
            f.write(text)
        return
    tachyon = shutil.which("tachyon-nox") or shutil.which("tachyon")
    refs = os.path.abspath(os.path.join("out", "sampled-refs"))
    os.makedirs(refs, exist_ok=True)
    machine = common.machine(a.rowtrace)
    with tempfile.TemporaryDirectory() as tmp:
        row = Row(a, tmp)
        peers = []
        if tachyon and os.path.isdir(TACHYON_SCENES):
            for scene in ("sc98ao.dat", "dnadof.dat"):
                peers.append(against_tachyon(a, row, tachyon, refs, scene, a.size, runs, a.out))
        else:
            print("sampled: tachyon-nox or tachyon-doc missing: no comparison with Tachyon", file=sys.stderr)
        own = [own_scene(row, refs, "soft", "scenes/examples/soft.json", "480x320", runs),
               own_scene(row, refs, "whitted-sphere-lights", whitted_sphere_lights(os.path.join(tmp, "w.json")),
                         "360x240", runs)]
    with open(os.path.join(a.out, "sampled.json"), "w") as f:
        json.dump({"runs": runs, "peers": peers, "own": own}, f, indent=1, default=str)
    text = report(a, machine, peers, own, runs)
    with open(os.path.join(a.out, "sampled.md"), "w") as f:
        f.write(text)
    print(text)


if __name__ == "__main__":
    main()
