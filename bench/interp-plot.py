#!/usr/bin/python3
"""Plots an interpolation sweep CSV (bench/interp-sweep.sh): share traced, PSNR, SSIM and
render time against koef, and quality against cost. Needs Debian's python3-matplotlib."""
import csv
import sys
from collections import defaultdict

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt


def main():
    path, out = sys.argv[1], sys.argv[2]
    stem = path.rsplit("/", 1)[-1].removesuffix(".csv")
    rows = [r for r in csv.DictReader(open(path)) if r["step"] != "1"]
    groups = defaultdict(list)
    for r in rows:
        groups[(r["scene"], r["size"])].append(r)
    metrics = [("traced_share", "share of pixels traced"), ("psnr", "PSNR vs full trace (dB)"),
               ("ssim", "SSIM vs full trace"), ("time_ratio", "render time / step 1")]
    for (scene, size), rs in groups.items():
        fig, axes = plt.subplots(1, len(metrics), figsize=(5 * len(metrics), 4))
        series = defaultdict(list)
        for r in rs:
            series[(r["interp"], r["similar"], r["step"])].append(r)
        for ax, (key, label) in zip(axes, metrics):
            for (interp, similar, step), pts in sorted(series.items()):
                pts.sort(key=lambda r: int(r["koef"]))
                ax.plot([int(r["koef"]) for r in pts], [float(r[key]) for r in pts], marker="o",
                        linestyle="-" if similar == "object" else "--", label=f"{interp} {similar} step {step}")
            ax.set_xlabel("koef (8-bit units)")
            ax.set_ylabel(label)
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=7)
        fig.suptitle(f"{scene} {size}, 4 spp")
        fig.tight_layout()
        fig.savefig(f"{out}/{stem}-{scene}-{size}.png", dpi=90)
        plt.close(fig)

        fig, ax = plt.subplots(figsize=(6, 4.5))
        for (interp, similar), marker in [(("row", "color"), "o"), (("row", "object"), "s"),
                                          (("block", "color"), "^"), (("block", "object"), "D")]:
            pts = [r for r in rs if r["interp"] == interp and r["similar"] == similar]
            ax.scatter([float(r["time_ratio"]) for r in pts], [float(r["psnr"]) for r in pts], marker=marker,
                       label=f"{interp} {similar}", alpha=0.7)
        ax.set_xlabel("render time / step 1")
        ax.set_ylabel("PSNR vs full trace (dB)")
        ax.set_title(f"quality against cost: {scene} {size}")
        ax.grid(alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(f"{out}/{stem}-{scene}-{size}-quality-cost.png", dpi=90)
        plt.close(fig)


if __name__ == "__main__":
    main()
