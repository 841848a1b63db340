"""Two rowtrace binaries against each other, in alternation: A B A B ... on each scene,
render seconds from the reports, medians and minima, and the ratio B/A. For checking
that a change keeps the speed (or by how much it changes it) on this noisy machine.

  /usr/bin/python3 bench/ab.py OLD/rowtrace NEW/rowtrace [--runs N] [--threads T] [--quick]
"""
import argparse
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402

SCENES = [("whitted", "1800x1200"), ("sphereflake", "1200x1200"), ("scenes/spd/teapot-3.nff", "1200x1200"),
          ("scenes/spd/balls-4.nff", "1200x1200"), ("whitted", "1800x1200 --step 3"),
          ("whitted", "1800x1200 --step 4 --interp block")]

p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
p.add_argument("a")
p.add_argument("b")
p.add_argument("--runs", type=int, default=5)
p.add_argument("--threads", type=int, default=1)
p.add_argument("--quick", action="store_true", help="600x600 and 3 runs")
args = p.parse_args()
runs = 3 if args.quick else args.runs
print(f"A: {args.a}\nB: {args.b}\n{common.machine(args.a)}; {runs} runs each, A and B alternating, "
      f"--aa 4 --threads {args.threads}\n")
print("| scene | settings | A median (min) s | B median (min) s | B/A median | B/A min |")
print("| --- | --- | ---: | ---: | ---: | ---: |")
for scene, settings in SCENES:
    words = settings.split()
    if args.quick:
        words[0] = "600x600"
    render_args = [scene, "--size"] + words + ["--aa", "4", "--threads", str(args.threads)]
    times = {"a": [], "b": []}
    for _ in range(runs):
        for which in ("a", "b"):
            times[which].append(common.render(getattr(args, which), render_args)["seconds"]["render"])
    (ma, na), (mb, nb) = common.median_and_min(times["a"]), common.median_and_min(times["b"])
    print(f"| {os.path.basename(scene)} | {' '.join(words)} | {ma:.3f} ({na:.3f}) | {mb:.3f} ({nb:.3f}) | "
          f"{mb / ma:.3f} | {nb / na:.3f} |", flush=True)
