#!/usr/bin/env python3
"""Turns bench/peers.sh's raw runs into docs/bench/peers.md: medians, every run, ratios.

Usage: peers-report.py RUNS_CSV META OUT_MD MACHINE VERSIONS QUICK RUNS
META lines: interp|scene|size|setting|psnr|tried, memory|what|kib|runs,
small|scene|median|min|max|runs.
"""
import csv
import datetime
import statistics
import sys

runs_csv, meta_path, out_md, machine, versions, quick, nruns = sys.argv[1:8]
quick = quick == "1"

rows = list(csv.DictReader(open(runs_csv)))
meta = [line.rstrip("\n").split("|") for line in open(meta_path) if line.strip()]

NAMES = {"rowtrace": "rowtrace", "tachyon": "Tachyon", "povray": "POV-Ray"}
STEP1 = "step 1"

# (scene, size, threads, program, setting) -> lists of own and wall seconds, in run order
groups = {}
for r in rows:
    key = (r["scene"], r["size"], int(r["threads"]), r["program"], r["setting"])
    g = groups.setdefault(key, {"own": [], "wall": []})
    g["own"].append(float(r["own_s"]))
    g["wall"].append(float(r["wall_s"]))


def med(values):
    return statistics.median(values)


def fmt(x):
    return "%.3f" % x if x < 10 else "%.2f" % x


scenes = []
for key in groups:
    if (key[0], key[1]) not in scenes:
        scenes.append((key[0], key[1]))
threads = sorted({key[2] for key in groups})

interp = {(m[1], m[2]): m for m in meta if m[0] == "interp"}


def variants(scene, size, t):
    """The rows of one scene and thread count: rowtrace step 1, rowtrace interp, peers."""
    keys = [k for k in groups if k[:3] == (scene, size, t)]
    order = {"rowtrace": 0, "tachyon": 1, "povray": 2}
    return sorted(keys, key=lambda k: (order[k[3]], k[4] != STEP1))


out = []
w = out.append
w("## Against Tachyon and POV-Ray")
w("")
if quick:
    w("**Quick run (`bench/peers.sh --quick`): small images, %s runs each, on a machine shared "
      "with other work. These numbers are noise-prone and show only that the benchmark "
      "works; they are not the comparison.**" % nruns)
    w("")
w("Machine: %s. %s." % (machine, versions))
w("Produced by `bench/peers.sh` (`make bench-peers`) on %s. Median of %s runs per row; "
  "the programs run in alternation (rowtrace step 1, rowtrace interpolated, Tachyon, "
  "POV-Ray, then again), after one untimed round. Same scene, resolution, 4 samples per "
  "pixel, maximum depth 5 (primary ray = 1) everywhere."
  % (datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d"), nruns))
w("")
w("*own s*: each program's own render time (rowtrace: report `seconds.render`; Tachyon: "
  "its `Ray Tracing Time`; POV-Ray: its `Trace Time`), tracing only: no scene parsing, "
  "bounding-volume build or image writing. *wall s*: the whole process, start to exit, "
  "writing a PPM image to a temporary folder.")
w("")
w("| scene | size | threads | program | setting | own s | wall s | own s, every run |")
w("| --- | --- | ---: | --- | --- | ---: | ---: | --- |")
for scene, size in scenes:
    for t in threads:
        for k in variants(scene, size, t):
            g = groups[k]
            w("| %s | %s | %d | %s | `%s` | %s | %s | %s |" % (
                scene, size, t, NAMES[k[3]], k[4], fmt(med(g["own"])), fmt(med(g["wall"])),
                " ".join(fmt(x) for x in g["own"])))
w("")

w("### Ratios")
w("")
w("How many times longer the peer takes than rowtrace (above 1: rowtrace is faster), "
  "from the medians above, own time / wall time.")
w("")
w("| scene | threads | peer | vs rowtrace step 1 (own / wall) | vs rowtrace interpolated (own / wall) |")
w("| --- | ---: | --- | ---: | ---: |")
for scene, size in scenes:
    for t in threads:
        keys = variants(scene, size, t)
        base = next(k for k in keys if k[3] == "rowtrace" and k[4] == STEP1)
        fast = next((k for k in keys if k[3] == "rowtrace" and k[4] != STEP1), None)
        for k in keys:
            if k[3] == "rowtrace":
                continue
            g = groups[k]

            def ratio(ref):
                if ref is None:
                    return "n/a"
                return "%.2fx / %.2fx" % (med(g["own"]) / med(groups[ref]["own"]),
                                          med(g["wall"]) / med(groups[ref]["wall"]))

            w("| %s | %d | %s | %s | %s |" % (scene, t, NAMES[k[3]], ratio(base), ratio(fast)))
w("")
if len(threads) > 1:
    t1, t2 = threads[0], threads[-1]
    w("Speed-up from %d to %d threads (own time, median / median):" % (t1, t2))
    w("")
    w("| scene | program | setting | speed-up |")
    w("| --- | --- | --- | ---: |")
    for scene, size in scenes:
        for k in variants(scene, size, t1):
            k2 = (scene, size, t2, k[3], k[4])
            if k2 in groups:
                w("| %s | %s | `%s` | %.2fx |" % (
                    scene, NAMES[k[3]], k[4], med(groups[k]["own"]) / med(groups[k2]["own"])))
    w("")

w("### What each program computes")
w("")
w("- **rowtrace**: `rowtrace render SCENE --size WxH --aa 4 --depth 5 --threads N -o out.ppm "
  "--report r.json`, 4 jittered samples per pixel. The interpolated row adds the setting "
  "named in the table, chosen per scene at this size: of `--step 4 --interp block`, "
  "`--step 3` (row, object similarity) and `--step 2`, the one with the fewest rays "
  "(traced plus probe rays) whose image is within PSNR >= 40 dB of rowtrace's own "
  "`--step 1` image (`rowtrace compare full.png interp.png --min-psnr 40`).")
for (scene, size), m in sorted(interp.items()):
    chosen = "`%s` (%s dB)" % (m[3], m[4]) if m[3] else "none reached 40 dB, no interpolated row"
    w("  - %s %s: %s; tried %s." % (scene, size, chosen, m[5]))
w("- **Tachyon**: `tachyon SCENE.nff -res W H -aasamples 3 -raydepth 5 -numthreads N "
  "-format PPM -o out.ppm`, run with the threads-only library `libtachyon-mt-thr.so.0` "
  "(package `libtachyon-mt-0`, POSIX threads, no OpenMP or MPI). `-aasamples 3` is the "
  "pixel's centre ray plus 3 jittered rays, averaged: 4 samples per pixel, on every pixel "
  "(Tachyon's `cam_aa_perspective_ray`). `-raydepth 5` counts the primary ray as 1, as "
  "rowtrace does. Tachyon reads the same NFF files but computes less: it has no "
  "refraction (NFF's transmittance is shown as transparency; these two scenes have none) "
  "and ignores NFF's `angle`, so its field of view is its own default, not 45 degrees: on "
  "balls-4 it sees more floor and the sky above the horizon. Its image is also mirrored "
  "left to right (the teapot's spout is on the right; rowtrace and POV-Ray, which agree "
  "with each other and with SPD's right-handed `from`/`at`/`up`, have it on the left).")
w("- **POV-Ray 3.7**: `povray +ISCENE.pov +W2W +H2H -A -D +WTN +FP +Oout.ppm -V`, for the "
  "SPD scenes with `+HIbench/peers-spd.inc` (`max_trace_level 5`, `adc_bailout 0`: the "
  "SPD protocol's depth, no adaptive cut-off; `whitted.pov` sets both itself). The image "
  "is traced at twice the width and height with antialiasing off: exactly 4 primary rays "
  "per output pixel on a regular 2x2 grid, the work of 4 samples per pixel. POV-Ray 3.7 "
  "has no exact fixed 4-sample mode: `+AM1 +A0.0 +R2` (every pixel supersampled, since "
  "its test is difference >= threshold) traces the pixel centre plus a 2x2 grid, 5 rays "
  "per pixel, 25 % more primary work; `+AM2 +R1` only averages the 4 pixel corners, "
  "about 1 new ray per pixel; `+AM2 +R2` about 6. The 2x2 box average down to WxH is "
  "not done (it is not part of any program's time); POV-Ray's image file is 4 times "
  "larger than the others' (PPM, a few ms to write, inside wall time only).")
w("- The SPD scenes' POV-Ray versions have no `assumed_gamma`, so POV-Ray writes linear "
  "values, like Tachyon; rowtrace writes sRGB-encoded values (its NFF background "
  "0.078 0.361 0.753 comes out as 79 162 225, Tachyon's as 19 92 192), so its images "
  "look lighter. This does not change the work done.")
w("")

w("### rowtrace alone: memory and a small frame")
w("")
for m in meta:
    if m[0] == "memory":
        kib = int(m[2])
        w("- Peak memory (maximum resident set, `/usr/bin/time -f %%M`, largest of %s runs) of "
          "`rowtrace render scenes/spd/balls-4.nff --size 1800x1200` (all cores, "
          "1 sample per pixel, PNG output): **%.1f MiB** (%d KiB); target < 150 MB." % (
              m[3], kib / 1024.0, kib))
for m in meta:
    if m[0] == "small":
        w("- Wall time of `rowtrace render %s --size 64x64 -o s.png --quiet` (the whole "
          "process, `hyperfine -N`, 3 warm-up runs): median **%.1f ms** of %s runs (min %.1f, "
          "max %.1f); target < 50 ms." % (
              m[1], float(m[2]) * 1e3, m[5], float(m[3]) * 1e3, float(m[4]) * 1e3))
w("")
w("Raw runs: `docs/bench/peers.csv` (one line per run: scene, size, threads, program, "
  "setting, run, own_s, wall_s).")

open(out_md, "w").write("\n".join(out) + "\n")
