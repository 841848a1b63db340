#!/usr/bin/python3
"""Writes the interpolation section of docs/benchmarks.md from an interp-sweep CSV: for
each scene and size, the cheapest setting of each mode that keeps a given quality, and
the settings the issue's targets name."""
import csv
import os
import sys
from collections import defaultdict


def fmt_row(r):
    return "| {interp} | {similar} | {step} | {koef} | {share:.1f} % | {psnr} | {ssim} | {ratio} | {lost} |".format(
        interp=r["interp"], similar=r["similar"], step=r["step"], koef=r["koef"],
        share=100 * float(r["traced_share"]), psnr=r["psnr"] if r["psnr"] == "inf" else "%.2f" % float(r["psnr"]),
        ssim="%.4f" % float(r["ssim"]), ratio="%.2f" % float(r["time_ratio"]), lost=r["lost_objects"])


def main():
    path, out, quick = sys.argv[1], sys.argv[2], sys.argv[3] == "1"
    rows = list(csv.DictReader(open(path)))
    stem = os.path.basename(path).removesuffix(".csv")
    groups = defaultdict(list)
    for r in rows:
        groups[(r["scene"], r["size"])].append(r)
    lines = ["## Interpolation sweep", ""]
    lines.append("`bench/interp-sweep.sh%s`: step 1..4 x koef x `row`/`block` x `color`/`object`, `--aa 4`, "
                 "each image compared with the full trace of the same scene and size. Time ratios come from one "
                 "render each (`seconds.render`, all threads) against one step-1 render; shares traced, PSNR and SSIM "
                 "are exact. CSV: `docs/bench/%s.csv`." % (" --quick" if quick else "", stem))
    header = ["| interp | similar | step | koef | traced | PSNR dB | SSIM | time / step 1 | lost objects |",
              "| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | ---: |"]
    for (scene, size), rs in groups.items():
        lines += ["", "### %s %s" % (scene, size), "",
                  "Cheapest setting of each mode by time ratio, at PSNR >= 40 dB (and >= 38 dB for block):", ""]
        lines += header
        for interp in ("row", "block"):
            floor = 40.0 if interp == "row" else 38.0
            for similar in ("color", "object"):
                ok = [r for r in rs if r["interp"] == interp and r["similar"] == similar and r["step"] != "1"
                      and (r["psnr"] == "inf" or float(r["psnr"]) >= floor)]
                if ok:
                    lines.append(fmt_row(min(ok, key=lambda r: float(r["time_ratio"]))))
                else:
                    lines.append("| %s | %s | - | - | none reaches %.0f dB | | | | |" % (interp, similar, floor))
        targets = [r for r in rs if r["koef"] == "3" and r["similar"] == "object" and
                   ((r["interp"] == "row" and r["step"] == "3") or (r["interp"] == "block" and r["step"] == "4"))]
        if targets:
            lines += ["", "The issue's target settings (koef 3): row step 3 object (<= 40 % traced, >= 40 dB, "
                      "<= 0.5x time) and block step 4 object (<= 20 %, >= 38 dB, <= 0.3x):", ""] + header
            lines += [fmt_row(r) for r in targets]
        for suffix in ("", "-quality-cost"):
            png = "%s-%s-%s%s.png" % (stem, scene, size, suffix)
            if os.path.exists(os.path.join(out, png)):
                lines += ["", "![%s %s%s](bench/%s)" % (scene, size, suffix.replace("-", " "), png)]
    with open(os.path.join(out, "interp.md.tmp"), "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(os.path.join(out, "interp.md.tmp"), os.path.join(out, "interp.md"))


main()
