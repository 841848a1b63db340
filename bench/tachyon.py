"""rowtrace against Tachyon on Tachyon's own scenes, and the .dat reader on a big file.

Speed: each of Tachyon's example scenes named below (Debian's tachyon-doc) is rendered by
`tachyon-nox` and by rowtrace, alternately (T R T R ...) after one untimed round, at the
scene's own resolution, with antialiasing off, 2 threads, both writing a PPM into a
temporary folder. The figure is the whole process, start to exit, as a user waits for it;
each program's own render time is given beside it (Tachyon's "Ray Tracing Time", the
report's seconds.render).

Parse: a VMD-like file (spheres and capped cylinders, each with its inline texture, as
VMD's TachyonDisplayDevice writes them) is generated into a temporary folder and loaded by `rowtrace render --no-image`; parse speed is the file's
bytes over the report's seconds.parse, peak memory the report's peak_memory_mb against the
binary scene (the bytes rank 0 broadcasts to a second rank).

Writes docs/bench/tachyon.md and docs/bench/tachyon.csv.
"""
import csv
import json
import os
import random
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(__file__))
import common  # noqa: E402

SCENES_DIR = "/usr/share/doc/tachyon/examples/scenes"
SCENES = ["dna", "trypsin4pti", "balls", "teapot", "lattice", "gridtest"]


def json_field(path, *keys):
    with open(path) as f:
        v = json.load(f)
    for k in keys:
        v = v[k]
    return v


def timed(cmd, cwd):
    start = time.perf_counter()
    p = subprocess.run(cmd, cwd=cwd, env=common.ENV, capture_output=True, text=True)
    wall = time.perf_counter() - start
    if p.returncode != 0:
        sys.exit(f"tachyon.py: {' '.join(cmd)} failed ({p.returncode}): {p.stderr.strip()}")
    return wall, p.stdout + p.stderr


def speed(a, tachyon, work, rows):
    runs = 3 if a.quick else a.runs
    table = []
    for scene in SCENES:
        out_t, out_r = os.path.join(work, "t.ppm"), os.path.join(work, "r.ppm")
        report = os.path.join(work, "r.json")
        t_cmd = [tachyon, scene + ".dat", "-aasamples", "0", "-numthreads", "2", "-format", "PPM",
                 "-o", out_t]
        r_cmd = [a.rowtrace, "render", scene + ".dat", "--threads", "2", "-q", "-o", out_r,
                 "--report", report]
        walls = {"tachyon": [], "rowtrace": []}
        own = {"tachyon": [], "rowtrace": []}
        for i in range(runs + 1):
            wt, log = timed(t_cmd, SCENES_DIR)
            m = re.search(r"Ray Tracing Time:\s*([0-9.]+)", log)
            wr, _ = timed(r_cmd, SCENES_DIR)
            if i == 0:
                continue  # untimed round: page cache, libraries
            walls["tachyon"].append(wt)
            walls["rowtrace"].append(wr)
            own["tachyon"].append(float(m.group(1)) if m else float("nan"))
            own["rowtrace"].append(json_field(report, "seconds", "render"))
            for prog in ("tachyon", "rowtrace"):
                rows.append(["speed", scene, prog, i, walls[prog][-1], own[prog][-1]])
        med = {k: statistics.median(v) for k, v in walls.items()}
        mins = {k: min(v) for k, v in walls.items()}
        omed = {k: statistics.median(v) for k, v in own.items()}
        table.append((scene, med, mins, omed, walls))
    return runs, table


def generate_vmd_like(path, spheres, cylinders, seed=7):
    """Spheres and capped cylinders as VMD's TachyonDisplayDevice writes them: one statement
    over several lines, each with its own inline Texture, colours from a palette of 33."""
    rng = random.Random(seed)
    palette = [f"{rng.random():.6g} {rng.random():.6g} {rng.random():.6g}" for _ in range(33)]
    texture = ("Texture\n  Ambient 0 Diffuse 0.65 Specular 0 Opacity 1\n"
               "  Phong Plastic 0.5 Phong_size 40 Color {} TexFunc 0\n\n")
    with open(path, "w") as f:
        f.write("# Molecular graphics exported from VMD-like generator\nBegin_Scene\n"
                "Resolution 64 64\nShader_Mode Full\n  Trans_VMD\n  Fog_VMD\nEnd_Shader_Mode\n"
                "Camera\n  Projection Perspective\n  Zoom 0.666667\n  Aspectratio 1\n"
                "  Antialiasing 0\n  Raydepth 8\n  Center 0 0 -300\n  Viewdir 0 0 1\n"
                "  Updir 0 1 0\nEnd_Camera\n"
                "Directional_Light Direction 0.1 -0.1 1 Color 1 1 1\nBackground 0 0 0\n")
        chunk = []
        for i in range(spheres):
            x, y, z = (rng.uniform(-100, 100) for _ in range(3))
            chunk.append(f"Sphere \n  Center {x:.6g} {y:.6g} {z:.6g} \n  Rad 0.5 \n" +
                         texture.format(palette[i % 33]))
            if len(chunk) == 10000:
                f.write("".join(chunk))
                chunk = []
        for i in range(cylinders):
            x, y, z = (rng.uniform(-100, 100) for _ in range(3))
            chunk.append(f"FCylinder\n  Base {x:.6g} {y:.6g} {z:.6g}\n  Apex {x + 0.7:.6g} "
                         f"{y + 0.3:.6g} {z - 0.2:.6g}\n  Rad 0.2 \n" +
                         texture.format(palette[i % 33]))
            if len(chunk) == 10000:
                f.write("".join(chunk))
                chunk = []
        f.write("".join(chunk))
        f.write("End_Scene \n")


def parse(a, work, rows):
    n = 250_000 if a.quick else a.objects // 2
    path = os.path.join(work, "vmd-like.dat")
    generate_vmd_like(path, n, n)
    size = os.path.getsize(path)
    report = os.path.join(work, "p.json")
    results = []
    for i in range(1 if a.quick else 3):
        subprocess.run(["cat", path], stdout=subprocess.DEVNULL, check=True)  # page cache
        subprocess.run([a.rowtrace, "render", path, "--no-image", "--size", "8x8", "-q",
                        "--threads", "2", "--report", report], env=common.ENV, check=True)
        p = json_field(report, "seconds", "parse")
        mem = json_field(report, "peak_memory_mb")
        results.append((p, mem))
        rows.append(["parse", "vmd-like", "rowtrace", i + 1, p, mem])
    # The binary scene: what rank 0 broadcasts to a second rank.
    subprocess.run(common.MPIRUN + ["-np", "2", a.rowtrace, "render", path, "--no-image",
                                    "--size", "8x8", "-q", "--threads", "1", "--report", report],
                   env=common.ENV, check=True)
    binary = json_field(report, "scene_bytes")
    os.remove(path)
    return 2 * n, size, results, binary


def main():
    def options(p):
        p.add_argument("--runs", type=int, default=5, help="timed runs per program and scene")
        p.add_argument("--objects", type=int, default=10_000_000,
                       help="spheres and cylinders in the generated file (half each)")
    a = common.arguments(__doc__.splitlines()[0], "docs/bench", add_options=options)
    tachyon = shutil.which("tachyon-nox") or shutil.which("tachyon")
    if not tachyon or not os.path.isdir(SCENES_DIR):
        sys.exit("tachyon.py: needs tachyon-bin-nox and tachyon-doc (make bench installs them)")
    rows = []
    with tempfile.TemporaryDirectory() as work:
        runs, table = speed(a, tachyon, work, rows)
        objects, size, parsed, binary = parse(a, work, rows)
    with open(os.path.join(a.out, "tachyon.csv"), "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["part", "scene", "program", "run", "wall_or_parse_s", "own_s_or_peak_mb"])
        w.writerows(rows)
    lines = ["## Against Tachyon on its own scenes (`bench/tachyon.sh`)", "",
             f"Machine: {common.machine(a.rowtrace)}. Tachyon: `{tachyon}` "
             "(Debian `tachyon-bin-nox`).", "",
             f"Whole process, start to exit, {runs} runs each, alternating Tachyon and rowtrace "
             "after one untimed round; antialiasing off, 2 threads, the scene's own resolution, "
             "a PPM written by both. *own*: each program's render time alone. Target: 3x.", "",
             "| scene | Tachyon median (min) s | rowtrace median (min) s | ratio of medians "
             "(of minima) | Tachyon own s | rowtrace own s |",
             "| --- | --- | --- | --- | --- | --- |"]
    for scene, med, mins, omed, _ in table:
        lines.append(f"| {scene} | {med['tachyon']:.3f} ({mins['tachyon']:.3f}) | "
                     f"{med['rowtrace']:.3f} ({mins['rowtrace']:.3f}) | "
                     f"{med['tachyon'] / med['rowtrace']:.2f}x "
                     f"({mins['tachyon'] / mins['rowtrace']:.2f}x) | {omed['tachyon']:.3f} | "
                     f"{omed['rowtrace']:.3f} |")
    p_med = statistics.median(p for p, _ in parsed)
    mem = max(m for _, m in parsed)
    lines += ["", f"Parsing a generated VMD-like file of {objects:,} objects (half spheres, half "
              f"capped cylinders, {size / 1e6:.0f} MB), `--threads 2`, {len(parsed)} runs: "
              f"median {p_med:.2f} s, **{size / 1e6 / p_med:.0f} MB/s** (target 200); "
              f"peak memory {mem:.0f} MB against a binary scene of {binary / 1e6:.0f} MB "
              f"(**{mem / (binary / 1e6):.2f}x**, target 2x; the peak includes the process's "
              "libraries and the BVH).", ""]
    with open(os.path.join(a.out, "tachyon.md"), "w") as f:
        f.write("\n".join(lines))
    print("\n".join(lines))


if __name__ == "__main__":
    main()
