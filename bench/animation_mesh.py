"""bench/animation-mesh.sh's driver: a moving big mesh, this build against a baseline
rowtrace, alternating; per-frame build seconds and the sequence's wall."""
import json
import os
import statistics
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import common  # noqa: E402


def options(p):
    p.add_argument("--baseline", help="a rowtrace that rebuilds the BVH every frame")
    p.add_argument("--runs", type=int, help="runs of each binary (default 3; 1 with --quick)")


a = common.arguments("A moving big mesh: per-frame builds and the sequence's wall", "out/animation-mesh",
                     "200k triangles, 24 frames, 1 run", options)
out = os.path.abspath(a.out)
triangles, frames = (200000, 24) if a.quick else (1000000, 60)
runs = a.runs or (1 if a.quick else 3)
size = "320x240"
if a.baseline and not os.access(a.baseline, os.X_OK):
    print(f"animation-mesh.sh: baseline {a.baseline} is not executable", file=sys.stderr)
    sys.exit(2)
mesh = os.path.join(out, "ball.obj")
subprocess.run([os.path.join(a.build, "displaced_sphere"), str(triangles), mesh], check=True,
               stdout=subprocess.DEVNULL)
scene = os.path.join(out, "moving-mesh.json")
json.dump({
    "name": "moving-mesh", "frames": frames, "fps": 24,
    "camera": {"eye": [0, 2.5, -6], "look_at": [0, 1.2, 0], "fov": 45},
    "lights": [{"position": [-4, 7, -5]}],
    "materials": [{"name": "floor", "color": [0.8, 0.8, 0.7]},
                  {"name": "clay", "color": [0.9, 0.5, 0.3], "specular": 0.4, "shininess": 20}],
    "objects": [
        {"type": "polygon", "material": "floor", "vertices": [[-9, 0, -9], [9, 0, -9], [9, 0, 9], [-9, 0, 9]]},
        {"type": "include", "file": "ball.obj", "transform": {"translate": [0, 1.2, 0]},
         "animate": {"rotate": {"axis": [0.3, 1, 0], "keys": [{"frame": 1, "value": 0}, {"frame": frames, "value": 180}]},
                     "translate": {"keys": [{"frame": 1, "value": [-1, 0, 0]}, {"frame": frames, "value": [1, 0, 1]}]}}},
    ]}, open(scene, "w"))

binaries = [("update", a.rowtrace)] + ([("rebuild", os.path.abspath(a.baseline))] if a.baseline else [])
load_start = open("/proc/loadavg").read().split()[0]
rows = []
for run in range(1, runs + 1):
    for name, binary in binaries:
        report = os.path.join(out, f"{name}-{run}.json")
        t = time.monotonic()
        subprocess.run([binary, "render", scene, "--size", size, "--aa", "1", "--frames", "all",
                        "--quiet", "--no-image", "--report", report], check=True, env=common.ENV)
        wall = time.monotonic() - t
        r = json.load(open(report))
        per_frame = [f["build_seconds"] for f in r["frames"]]
        rows.append({"binary": name, "run": run, "wall": wall, "total_build": r["totals"]["build_seconds"],
                     "shared_build": r["totals"].get("shared_build_seconds", 0.0),
                     "frame_build_median": statistics.median(per_frame), "frame_build_max": max(per_frame),
                     "render": r["totals"]["render_seconds"], "accel": r.get("accel", "rebuild")})
        print(f"animation-mesh: run {run} {name}: wall {wall:.2f} s, builds {rows[-1]['total_build']:.3f} s",
              file=sys.stderr)
load_end = open("/proc/loadavg").read().split()[0]
with open(os.path.join(out, "animation-mesh.csv"), "w") as f:
    keys = list(rows[0])
    f.write(",".join(keys) + "\n")
    for row in rows:
        f.write(",".join(str(row[k]) for k in keys) + "\n")


def stat(name, key, scale=1.0):
    values = [r[key] * scale for r in rows if r["binary"] == name]
    return statistics.median(values), min(values)


lines = ["## A moving big mesh (`bench/animation-mesh.sh`)", "",
         f"A displaced sphere of {triangles:,} triangles turning and travelling over a floor, "
         f"{frames} frames at {size} `--aa 1`, one process, no image written; {runs} alternating "
         f"run{'s' if runs > 1 else ''} of each binary, load average {load_start} at the start and "
         f"{load_end} at the end. {common.machine(a.rowtrace)}.", "",
         "| binary | BVH | a frame's build, ms (median / min of runs' medians) | all builds, s | "
         "sequence wall, s (median / min) | summed renders, s (median / min) |",
         "| --- | --- | ---: | ---: | ---: | ---: |"]
for name, _ in binaries:
    fb, fbm = stat(name, "frame_build_median", 1000)
    tb, tbm = stat(name, "total_build")
    w, wm = stat(name, "wall")
    rs, rsm = stat(name, "render")
    accel = next(r["accel"] for r in rows if r["binary"] == name)
    how = "instances, built once" if accel == "instances" else "rebuilt every frame"
    lines.append(f"| {name} | {how} | {fb:.3f} / {fbm:.3f} | {tb:.2f} / {tbm:.2f} | {w:.2f} / {wm:.2f} | {rs:.2f} / {rsm:.2f} |")
if a.baseline:
    lines += ["", f"The rebuild is `{os.path.abspath(a.baseline)}`."]
    pairs = [next(r for r in rows if r["binary"] == "rebuild" and r["run"] == run)["wall"] /
             next(r for r in rows if r["binary"] == "update" and r["run"] == run)["wall"] for run in range(1, runs + 1)]
    lines += ["", f"Sequence wall, rebuild / update: {statistics.median(pairs):.2f}x on the median of "
              f"the runs' pairs ({', '.join('%.2f' % p for p in pairs)})."]
else:
    lines += ["", "No `--baseline` given: this build's figures only."]
lines += ["", "The update's all-builds figure includes its one build of what the frames share "
          "(`shared_build_seconds` in the report). What the update's frames still spend beyond "
          "their render and build is mostly the frame's scene: a transformed copy of the base "
          "scene, a pass over every vertex of the moving mesh (docs/animation.md)."]
os.makedirs("docs/bench", exist_ok=True)
open("docs/bench/animation-mesh.md", "w").write("\n".join(lines) + "\n")
json.dump(rows, open(os.path.join(out, "animation-mesh.json"), "w"), indent=2)
print("wrote docs/bench/animation-mesh.md", file=sys.stderr)
