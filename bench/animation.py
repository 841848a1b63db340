"""Driver of bench/animation.sh (see there). Every figure comes from this one run; the
sequences alternate 1 rank, 2 ranks, 1 rank, 2 ranks, ..."""
import json
import os
import shutil
import statistics
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))
import common  # noqa: E402

a = common.arguments("orbit as one job, as separate jobs, on 1 and 2 ranks, and in POV-Ray",
                     "out/animation", add_options=lambda p: p.add_argument(
                         "--runs", type=int, help="sequences of each rank count (default 3; 2 with --quick)"))
rowtrace, out = a.rowtrace, os.path.abspath(a.out)
FRAMES = 24 if a.quick else 240
SIZE = "320x180" if a.quick else "640x360"
W, H = (int(v) for v in SIZE.split("x"))
RUNS = a.runs or (2 if a.quick else 3)
STRIDE = 4 if a.quick else 8        # separate jobs: every STRIDE-th frame, scaled by STRIDE
POV_FRAMES = 6 if a.quick else 24   # POV-Ray: frames 1..POV_FRAMES of the 240
RENDER = ["render", "orbit", "--size", SIZE, "--aa", "4", "--threads", "1", "--quiet"]
tmp = os.path.join(out, "tmp")
load_start = os.getloadavg()[0]  # the machine is shared: how busy it was goes in the record


def run(cmd, **kw):
    t = time.monotonic()
    subprocess.run(cmd, check=True, env=common.ENV, stdout=subprocess.DEVNULL, **kw)
    return time.monotonic() - t


def fresh(path):
    shutil.rmtree(path, ignore_errors=True)
    os.makedirs(path)
    return path


def sequence(ranks, i, profile=False):
    """Wall seconds of the whole sequence (writing PNG frames) and its report."""
    d = fresh(os.path.join(tmp, "seq"))
    report = os.path.join(out, "seq-%d-%d.json" % (ranks, i))
    extra = ["--profile", os.path.join(out, "profiles", "p-%04d.csv")] if profile else []
    launcher = common.MPIRUN + ["-np", str(ranks)] if ranks > 1 else []
    wall = run(launcher + [rowtrace] + RENDER + ["--frames", "1-%d" % FRAMES, "-o",
                                                 os.path.join(d, "o-%04d.png"), "--report", report] + extra)
    return wall, json.load(open(report))


os.makedirs(os.path.join(out, "profiles"), exist_ok=True)
seq = {1: [], 2: []}
for i in range(RUNS):
    for ranks in (1, 2):
        wall, rep = sequence(ranks, i, profile=(ranks == 1 and i == 0))
        seq[ranks].append((wall, rep))
        print("sequence %d rank(s), run %d: %.2f s wall, %.2f s summed frame renders" % (
            ranks, i + 1, wall, rep["totals"]["render_seconds"]), flush=True)

# Separate single-frame jobs on 2 ranks: the job's wall, and what it spends outside
# rendering its frame (MPI start-up, load, write, exit): "one start-up".
separate, startup = [], []
d = fresh(os.path.join(tmp, "single"))
for rep_i in range(2):
    total = 0.0
    for f in range(1, FRAMES + 1, STRIDE):
        report = os.path.join(out, "single.json")
        wall = run(common.MPIRUN + ["-np", "2", rowtrace] + RENDER + [
            "--frames", str(f), "-o", os.path.join(d, "s.png"), "--report", report])
        total += wall
        startup.append(wall - json.load(open(report))["frames"][0]["render_seconds"])
    separate.append(total * STRIDE)
    print("separate jobs, pass %d: %.2f s for %d frames (scaled from every %d-th)" % (
        rep_i + 1, separate[-1], FRAMES, STRIDE), flush=True)

# The simulator, for 2 single-threaded ranks: the 1-rank run's per-frame profiles joined
# into one stream of bands, as the dynamic schedule hands a sequence out with no barrier
# between frames.
joined = os.path.join(out, "profiles", "sequence.csv")
with open(joined, "w") as j:
    band = row = 0
    for f in range(1, FRAMES + 1):
        lines = open(os.path.join(out, "profiles", "p-%04d.csv" % f)).read().splitlines()
        if f == 1:
            j.write(lines[0] + "\n" + lines[1] + "\n")  # "# width=...", the column names
        for line in lines[2:]:
            _, _, rows, seconds, nbytes = line.split(",")
            j.write("%d,%d,%s,%s,%s\n" % (band, row, rows, seconds, nbytes))
            band, row = band + 1, row + int(rows)
res = subprocess.run([rowtrace, "simulate", "--profile", joined, "--network", "local", "--cores-per-node", "2",
                      "--threads", "1", "--workers", "2", "--schedule", "dynamic", "--json"],
                     check=True, capture_output=True, text=True)
predicted = json.loads(res.stdout)[0]["seconds"]

# POV-Ray: the same orbit at twice the size without antialiasing (4 rays a pixel on a
# 2x2 grid, as bench/peers.sh), 2 threads, frames 1..POV_FRAMES of +KFI1 +KFF240.
pov = []
if shutil.which("povray"):
    d = fresh(os.path.join(tmp, "pov"))
    for rep_i in range(2):
        pov.append(run(["povray", "+I" + os.path.abspath("scenes/peers/orbit.pov"), "+W%d" % (2 * W),
                        "+H%d" % (2 * H), "-A", "-D", "+WT2", "+FN", "+O" + os.path.join(d, "p.png"), "-V",
                        "+KFI1", "+KFF240", "+SF1", "+EF%d" % POV_FRAMES], cwd=d, stderr=subprocess.DEVNULL))
        print("POV-Ray %d frames: %.2f s" % (POV_FRAMES, pov[-1]), flush=True)

med = statistics.median
walls = {r: [w for w, _ in seq[r]] for r in seq}
# The render span: from the first frame's render to the last frame's last row (a build
# without it has frames that do not overlap: their sum).
span = lambda rep: rep["totals"].get("render_span_seconds", rep["totals"]["render_seconds"])  # noqa: E731
renders2 = [span(rep) for _, rep in seq[2]]
frames_wall2 = [rep["totals"]["frames_wall_seconds"] for _, rep in seq[2]]
one_startup = med(startup)
ratio_seq = [w / (span(rep) + one_startup) for w, rep in seq[2]]
min_sim_err = 100 * (predicted - min(renders2)) / min(renders2)
vs_separate = med(separate) / med(walls[2])
scaling = [w1 / w2 for w1, w2 in zip(walls[1], walls[2])]
sim_err = 100 * (predicted - med(renders2)) / med(renders2)
per_frame_rt = med(walls[2]) / FRAMES
per_frame_pov = med(pov) / POV_FRAMES if pov else 0

checks = [
    ("sequence wall / (render span + one start-up), 2 ranks (best run %.3f)" % min(ratio_seq),
     "%.3f" % med(ratio_seq), "<= 1.1", med(ratio_seq) <= 1.1),
    ("%d separate 2-rank jobs / the sequence on 2 ranks (wall)" % FRAMES, "%.2fx" % vs_separate, ">= 3x",
     vs_separate >= 3),
    ("1 rank / 2 ranks x 1 thread, whole sequence (wall; minima %.2fx)" % (min(walls[1]) / min(walls[2])),
     "%.2fx" % med(scaling), ">= 1.85x", med(scaling) >= 1.85),
    ("simulator's 2-rank prediction from the joined per-frame profiles vs the render span (vs the fastest run: "
     "%+.1f %%)" % min_sim_err, "%+.1f %%" % sim_err, "within 15 %", abs(sim_err) <= 15),
]
if pov:
    checks.append(("POV-Ray / rowtrace, seconds a frame (wall, 2 CPUs each)",
                   "%.1fx" % (per_frame_pov / per_frame_rt), ">= 10x", per_frame_pov / per_frame_rt >= 10))

fmt = lambda xs: " ".join("%.2f" % x for x in sorted(xs))  # noqa: E731
lines = [
    "## Animation (`bench/animation.sh`)",
    "",
    "`orbit`, frames 1-%d at %s, `--aa 4`, one thread a rank, PNG frames written; %d runs of each "
    "sequence alternating 1 rank, 2 ranks (medians, runs in brackets). Machine: %s; load average %.1f "
    "at the start, %.1f at the end. Produced by `bench/animation.sh`%s." % (
        FRAMES, SIZE, RUNS, common.machine(rowtrace), load_start, os.getloadavg()[0],
        " --quick" if a.quick else ""),
    "",
    "| check | figure | target | met |",
    "| --- | ---: | --- | --- |",
] + ["| %s | %s | %s | %s |" % (c[0], c[1], c[2], "yes" if c[3] else "**no**") for c in checks] + [
    "",
    "| measurement | median | runs |",
    "| --- | ---: | --- |",
    "| sequence, 1 rank: wall s | %.2f | %s |" % (med(walls[1]), fmt(walls[1])),
    "| sequence, 2 ranks: wall s | %.2f | %s |" % (med(walls[2]), fmt(walls[2])),
    "| 1 rank / 2 ranks, run by run (alternating pairs) | %.2fx | %s |" % (med(scaling), fmt(scaling)),
    "| sequence, 2 ranks: render span s (first frame's render to last frame's last row) | %.2f | %s |" % (
        med(renders2), fmt(renders2)),
    "| sequence, 2 ranks: summed frame wall s (set-up, render, hand-off) | %.2f | %s |" % (
        med(frames_wall2), fmt(frames_wall2)),
    "| one start-up (a 1-frame 2-rank job's wall minus its render), s | %.3f | min %.3f, max %.3f, %d jobs |" % (
        one_startup, min(startup), max(startup), len(startup)),
    "| %d separate 2-rank jobs, s (every %d-th frame timed, x%d) | %.2f | %s |" % (
        FRAMES, STRIDE, STRIDE, med(separate), fmt(separate)),
    "| simulator, 2 ranks, %d frame profiles joined into one stream, s | %.2f | one prediction |" % (
        FRAMES, predicted),
]
if pov:
    lines.append("| POV-Ray 3.7, frames 1-%d of +KFI1 +KFF240 at %dx%d -A, +WT2, s | %.2f | %s |" % (
        POV_FRAMES, 2 * W, 2 * H, med(pov), fmt(pov)))
    lines.append("| seconds a frame: rowtrace (2 ranks, whole-sequence wall / frames) / POV-Ray | %.4f / %.3f | |" % (
        per_frame_rt, per_frame_pov))
lines += [
    "",
    "Separate jobs pay MPI's start-up, the scene's load and the image's write for every frame; the",
    "sequence pays start-up and load once and writes each frame on a thread of rank 0 while the",
    "next renders. Under the dynamic schedule the ranks go from one frame's bands to the next's",
    "with no set-up or barrier between frames, so frames overlap: the render span, not the sum",
    "of frame times, is what the sequence spends rendering (docs/animation.md).",
]
os.makedirs("docs/bench", exist_ok=True)
open("docs/bench/animation.md", "w").write("\n".join(lines) + "\n")
json.dump({"checks": [list(c) for c in checks], "walls": walls, "separate": separate, "startup": startup,
           "predicted": predicted, "pov": pov}, open(os.path.join(out, "animation.json"), "w"), indent=2)
print("\n".join(lines))
shutil.rmtree(tmp, ignore_errors=True)
sys.exit(0 if all(c[3] for c in checks) else 1)
