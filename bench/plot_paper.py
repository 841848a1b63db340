"""Figures in the manner of the paper's Fig. 1 and Fig. 2: render time against processes, one
line per step and threshold; the paper's method and rowtrace's side by side.
Usage: /usr/bin/python3 bench/plot_paper.py paper.json OUTDIR (needs Debian python3-matplotlib)."""
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

rows = json.load(open(sys.argv[1]))
outdir = sys.argv[2]
cores = os.cpu_count()
names = {"600x600": "paper-fig1-600x600.png", "1800x1200": "paper-fig2-1800x1200.png"}
colours = {2: plt.cm.Blues, 3: plt.cm.Reds}
for size, name in names.items():
    mine = [r for r in rows if r["size"] == size]
    if not mine:
        continue
    methods = [m for m in ("paper", "rowtrace") if any(r["method"] == m for r in mine)]
    fig, axes = plt.subplots(1, len(methods), figsize=(6 * len(methods), 4.2), dpi=110, sharey=True, squeeze=False)
    for ax, method in zip(axes[0], methods):
        rs = [r for r in mine if r["method"] == method]
        procs = sorted({r["processes"] for r in rs})
        koefs = sorted({r["koef"] for r in rs if r["koef"] != ""})
        for step in sorted({r["step"] for r in rs}):
            for i, koef in enumerate([""] if step == 1 else koefs):
                pts = sorted((r["processes"], r["seconds"]) for r in rs if r["step"] == step and r["koef"] == koef)
                if not pts:
                    continue
                if step == 1:
                    style = dict(color="black", linewidth=2, label="step 1 (no interpolation)")
                else:
                    shade = colours.get(step, plt.cm.Greens)(0.45 + 0.5 * i / max(1, len(koefs) - 1))
                    style = dict(color=shade, linewidth=1.2, label="step %d, koef %s" % (step, koef))
                ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", markersize=3, **style)
        ax.axvspan(cores + 0.5, max(procs) + 0.5, color="0.92", zorder=0)
        ax.set_xticks(procs)
        ax.set_xlabel("processes (shaded: more than the %d cores, oversubscribed)" % cores, fontsize=8)
        ax.set_title("%s, %s method" % (size, method), fontsize=10)
        ax.grid(True, alpha=0.3)
        ax.set_ylim(bottom=0)
    axes[0][0].set_ylabel("render time, s")
    axes[0][-1].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(os.path.join(outdir, name))
    print("wrote", os.path.join(outdir, name))
