"""Time to reach 40 dB on whitted: rowtrace against POV-Ray, each against its own
256-samples-per-pixel reference, the settings of both alternating within each run.

rowtrace's reference is `--aa 256 --min-weight 0` (as bench/quality.py's); POV-Ray's is the
scene rendered at 16 x 16 times the size with no antialiasing, averaged over each 16 x 16
block in linear light: a regular grid of 256 samples per pixel (POV-Ray's own `+AM1 +R9`
stops at 81, and `+AM2 +A0` does not subdivide where corners agree). POV-Ray writes 16-bit
linear PPM (`File_Gamma=1.0`), which is encoded here as 8-bit sRGB, as rowtrace's PNG is;
both are then compared by `rowtrace compare`. Times are each process's wall seconds, the
same measure for both renderers, with their own render (rowtrace) and trace (POV-Ray)
seconds beside them. Writes OUT/peers-quality.md.

  /usr/bin/python3 bench/peers-quality.py BUILD [--quick] [--out DIR] [--runs N] [--size WxH]
"""
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402
import quality  # noqa: E402

GOAL_DB = 40.0
TARGET = 10.0  # issue 14: rowtrace at least 10x faster to 40 dB
POV_SCENE = "scenes/peers/whitted.pov"
SUPER = 16  # the POV-Ray reference's samples per pixel side
# POV-Ray's adaptive methods over thresholds and depths that bracket 40 dB here (settings far
# past it, such as +AM2 +R5, took 18 to 31 s and are left out); +AM1 supersamples a pixel
# that differs from a neighbour by more than +A with +R x +R rays, +AM2 subdivides it
# recursively up to +R levels.
POV_SETTINGS = [("-A", ["-A"])] + [
    ("+AM2 +A%s +R%d" % (a, r), ["+AM2", "+A" + a, "+R%d" % r])
    for a, r in (("0.1", 3), ("0.01", 3), ("0.003", 3), ("0.01", 4), ("0.003", 4))] + [
    ("+AM1 +A%s +R%d" % (a, r), ["+AM1", "+A" + a, "+R%d" % r])
    for a, r in (("0.03", 4), ("0.1", 5), ("0.03", 5), ("0.01", 5), ("0.1", 6), ("0.03", 6), ("0.0", 6))]
ROWTRACE_SETTINGS = [(label, args) for label, _, args in quality.SETTINGS] + [
    (" ".join(args), args) for args in (
        ["--aa", "25"], ["--aa-max", "25"], ["--aa-max", "25", "--aa-threshold", "8"],
        ["--aa-max", "25", "--aa-threshold", "10"], ["--aa-max", "36"],
        ["--aa-max", "36", "--aa-threshold", "8"], ["--aa-max", "25", "--step", "3"],
        ["--aa-max", "36", "--step", "3"])]


def read_ppm16(path):
    with open(path, "rb") as f:
        data = f.read()
    fields, i = [], 0
    while len(fields) < 4:
        while data[i:i + 1].isspace():
            i += 1
        if data[i:i + 1] == b"#":
            i = data.index(b"\n", i)
            continue
        j = i
        while not data[j:j + 1].isspace():
            j += 1
        fields.append(data[i:j])
        i = j
    w, h, maxval = int(fields[1]), int(fields[2]), int(fields[3])
    dtype = ">u2" if maxval > 255 else "u1"
    pixels = np.frombuffer(data, dtype=dtype, count=w * h * 3, offset=i + 1).reshape(h, w, 3)
    return pixels.astype(np.float64) / maxval


def write_srgb_ppm(linear, path):
    c = np.clip(linear, 0.0, 1.0)
    srgb = np.where(c <= 0.0031308, 12.92 * c, 1.055 * np.power(c, 1 / 2.4) - 0.055)
    h, w, _ = srgb.shape
    with open(path, "wb") as f:
        f.write(b"P6\n%d %d\n255\n" % (w, h))
        f.write(np.rint(srgb * 255).astype(np.uint8).tobytes())


def povray(args, w, h, out16):
    """Renders POV_SCENE; returns (wall seconds, POV-Ray's trace seconds, samples a pixel)."""
    cmd = ["povray", "+I" + POV_SCENE, "+W%d" % w, "+H%d" % h, "-D", "+WT2", "+FP16", "File_Gamma=1.0",
           "+O" + out16] + args
    t0 = time.monotonic()
    r = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.monotonic() - t0
    if r.returncode != 0:
        sys.exit("peers-quality: %s failed: %s" % (" ".join(cmd), r.stderr[-2000:]))
    trace = re.search(r"Trace Time:.*\(([\d.]+) seconds\)", r.stderr)
    spp = re.search(r"Smpls/Pxl:\s*([\d.]+)", r.stderr)
    return wall, float(trace.group(1)) if trace else float("nan"), float(spp.group(1)) if spp else 1.0


def pov_reference(w, h, cache, tmp):
    path = os.path.join(cache, "pov-ref-whitted-%dx%d.ppm" % (w, h))
    if not os.path.exists(path):
        print("peers-quality: rendering POV-Ray's reference %s at %dx%d (cached for later runs)"
              % (path, w * SUPER, h * SUPER), file=sys.stderr)
        big = os.path.join(tmp, "big.ppm")
        povray(["-A"], w * SUPER, h * SUPER, big)
        fine = read_ppm16(big)
        os.remove(big)
        coarse = fine.reshape(h, SUPER, w, SUPER, 3).mean(axis=(1, 3))
        write_srgb_ppm(coarse, path + ".tmp.ppm")
        os.replace(path + ".tmp.ppm", path)
    return path


def rowtrace_run(rowtrace, size, args, image=None):
    """(wall seconds, report) of one render."""
    t0 = time.monotonic()
    rep = common.render(rowtrace, ["whitted", "--size", size] + args + (["-o", image] if image else []))
    return time.monotonic() - t0, rep


def compare(rowtrace, ref, image):
    return quality.Bench(rowtrace, None).compare(ref, image)


def main():
    def options(p):
        p.add_argument("--cache", default="out/quality")
        p.add_argument("--runs", type=int, default=3)
        p.add_argument("--size", default="600x400")

    a = common.arguments(__doc__.splitlines()[0], "docs/bench", "300x200 and 2 runs", options)
    rowtrace = a.rowtrace
    runs, size = (2, "300x200") if a.quick else (a.runs, a.size)
    w, h = (int(v) for v in size.split("x"))
    os.makedirs(a.cache, exist_ok=True)
    rows = {}
    with tempfile.TemporaryDirectory() as tmp:
        rt_ref = quality.reference(quality.Bench(rowtrace, tmp), "whitted", "whitted", size, a.cache)
        pov_ref = pov_reference(w, h, a.cache, tmp)
        img16, img8, png = (os.path.join(tmp, n) for n in ("p16.ppm", "p8.ppm", "r.png"))
        for run in range(runs):
            for label, args in POV_SETTINGS:
                wall, own, spp = povray(args, w, h, img16)
                r = rows.setdefault(("POV-Ray", label), {"wall": [], "own": [], "spp": spp})
                if run == 0:
                    write_srgb_ppm(read_ppm16(img16), img8)
                    r["psnr"], r["ssim"] = compare(rowtrace, pov_ref, img8)
                r["wall"].append(wall)
                r["own"].append(own)
            for label, args in ROWTRACE_SETTINGS:
                wall, rep = rowtrace_run(rowtrace, size, args, png if run == 0 else None)
                r = rows.setdefault(("rowtrace", label), {"wall": [], "own": [],
                                                          "spp": rep["primary_samples"] / rep["pixels"]})
                if run == 0:
                    r["psnr"], r["ssim"] = compare(rowtrace, rt_ref, png)
                r["wall"].append(wall)
                r["own"].append(rep["seconds"]["render"])
    report(rows, runs, size, rowtrace, a.out)


def report(rows, runs, size, rowtrace, out):
    md = ["## Time to 40 dB: rowtrace against POV-Ray (`bench/peers-quality.sh`)", "",
          "whitted %s, each renderer against its own 256-samples-per-pixel reference (how each is made: "
          "`bench/peers-quality.py`); both on 2 threads. Wall seconds of the whole process, medians and minima "
          "of %d runs, every setting of both taken in turn in each run; *own* is rowtrace's render seconds "
          "or POV-Ray's trace seconds (medians). Machine: %s." % (size, runs, common.machine(rowtrace)), "",
          "| renderer | setting | PSNR | SSIM | samples/pixel | wall s median (min) | own s |",
          "| --- | --- | ---: | ---: | ---: | ---: | ---: |"]
    best = {}
    for (who, label), r in rows.items():
        r["median"], r["min"] = common.median_and_min(r["wall"])
        md.append("| %s | `%s` | %s | %.4f | %.1f | %.3f (%.3f) | %.3f |" % (
            who, label, quality.fmt_psnr(r["psnr"]), r["ssim"], r["spp"], r["median"], r["min"],
            statistics.median(r["own"])))
        if r["psnr"] >= GOAL_DB and (who not in best or r["median"] < rows[(who, best[who])]["median"]):
            best[who] = label
    md += ["", "Fastest to reach %.0f dB:" % GOAL_DB, ""]
    for who in ("rowtrace", "POV-Ray"):
        if who in best:
            r = rows[(who, best[who])]
            md.append("- %s: `%s`, %s in %.3f s (wall, median; own %.3f s)." % (
                who, best[who], quality.fmt_psnr(r["psnr"]), r["median"], statistics.median(r["own"])))
        else:
            md.append("- %s: no setting tried reaches %.0f dB." % (who, GOAL_DB))
    if len(best) == 2:
        rt, pov = rows[("rowtrace", best["rowtrace"])], rows[("POV-Ray", best["POV-Ray"])]
        ratio = pov["median"] / rt["median"]
        own = statistics.median(pov["own"]) / statistics.median(rt["own"])
        md += ["", "rowtrace is **%.1fx** faster to %.0f dB by wall time (%.1fx by own render/trace time); "
               "target >= %.0fx: %s." % (ratio, GOAL_DB, own, TARGET, "met" if ratio >= TARGET else "**missed**")]
    md.append("")
    with open(os.path.join(out, "peers-quality.md"), "w") as f:
        f.write("\n".join(md))
    print("\n".join(md))


if __name__ == "__main__":
    main()
