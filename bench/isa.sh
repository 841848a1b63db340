#!/usr/bin/env bash
# The portable build (baseline x86-64, the ISA code chosen at run time) against a
# -DROWTRACE_NATIVE=ON build, and each ISA the CPU runs forced by ROWTRACE_ISA: one
# thread, 1200x1200 --aa 4, runs alternating between the binaries. docs/bench/isa.md.
# Usage: bench/isa.sh BUILD [--quick] [--out DIR] [--native NATIVE_BUILD] [--runs N]
#   [--baseline OTHER_BUILD]
# Without --native the native build is made beside BUILD, in BUILD-native. --baseline adds
# another binary's column (a native build of an older commit, say).
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/lib.sh
bench_options=(--native --runs --baseline)
bench_args docs/bench "$@"
native=${bench_opt[--native]:-}
if [[ -z $native ]]; then
  native=$build-native
  cmake -S . -B "$native" -G Ninja -DCMAKE_BUILD_TYPE=Release -DROWTRACE_NATIVE=ON >/dev/null
  cmake --build "$native" --target rowtrace >/dev/null
fi
[[ -x $native/rowtrace ]] || { echo "$0: no $native/rowtrace" >&2; exit 2; }
baseline=${bench_opt[--baseline]:-}
[[ -z $baseline || -x $baseline/rowtrace ]] || { echo "$0: no $baseline/rowtrace" >&2; exit 2; }
runs=${bench_opt[--runs]:-5}
size=1200x1200
((quick)) && runs=3 size=600x600
"$PY" - "$(realpath "$native/rowtrace")" "$ROWTRACE" "$runs" "$size" "$(bench_machine)" \
  "$(date -u +%Y-%m-%d)" "${baseline:+$(realpath "$baseline/rowtrace")}" >"$out/isa.md.tmp" <<'PYEOF'
import json
import os
import subprocess
import sys
import tempfile

sys.path.insert(0, "bench")
import common  # noqa: E402

native, portable, runs, size, machine, date, baseline = sys.argv[1:]
runs = int(runs)
scenes = ["whitted", "scenes/spd/balls-4.nff", "scenes/spd/teapot-3.nff"]
info = subprocess.run([portable, "info"], capture_output=True, text=True, check=True).stdout
isas = next(l for l in info.splitlines() if l.startswith("cpu")).split("runs ")[1].split(";")[0]
isas = [i.strip() for i in isas.split(",")]


def run(binary, scene, isa=None):
    """(CPU seconds of the process, render seconds of its report, intersector)."""
    env = dict(common.ENV)
    env.pop("ROWTRACE_ISA", None)
    if isa:
        env["ROWTRACE_ISA"] = isa
    with tempfile.NamedTemporaryFile(suffix=".json") as report:
        p = subprocess.Popen([binary, "render", scene, "--size", size, "--aa", "4", "--threads", "1",
                              "--quiet", "--no-image", "--report", report.name], env=env)
        _, status, usage = os.wait4(p.pid, 0)
        if status != 0:
            sys.exit(f"{binary} render {scene} failed")
        r = json.load(open(report.name))
    if isa and r.get("isa") != isa:
        sys.exit(f"{binary} ran {r.get('isa')}, not the {isa} forced")
    return usage.ru_utime + usage.ru_stime, r["seconds"]["render"], r["intersector"]


def cell(values):
    m, n = common.median_and_min(values)
    return f"{m:.3f} ({n:.3f})"


def ratio(a, b):
    (ma, na), (mb, nb) = common.median_and_min(a), common.median_and_min(b)
    return f"{mb / ma:.3f} / {nb / na:.3f}"


print("## Portable build with ISA dispatch against a native build\n")
print(f"`bench/isa.sh`, {date}: {machine}. One thread, {size} `--aa 4`, {runs} runs of each "
      "binary and ISA, alternating. Native: a build with `-march=native` (the `--native` "
      "binary); portable: this build (baseline x86-64, the ISA code chosen at start-up), "
      "with the ISA it chooses and with each one forced by `ROWTRACE_ISA`. CPU seconds of "
      "the process (user and system: the other work on this shared machine disturbs them "
      "less than the wall clock), median (minimum); the ratios are portable against native, "
      "of the medians / of the minima, for CPU seconds and for the report's render "
      "seconds." + (f" Baseline: `{os.path.relpath(baseline)}`, with its ratios." if baseline else "") + "\n")
cols = (["baseline"] if baseline else []) + ["native", "portable"] + [f"portable, {i}" for i in isas]
binaries = {"baseline": baseline, "native": native}
print("| scene | intersector | " + " | ".join(f"{c} CPU s" for c in cols) +
      " | portable/native, CPU | portable/native, render |" +
      (" portable/baseline, CPU | portable/baseline, render |" if baseline else ""))
print("| --- | --- |" + " ---: |" * (len(cols) + (4 if baseline else 2)))
for scene in scenes:
    cpu = {c: [] for c in cols}
    wall = {c: [] for c in cols}
    kind = "?"
    for _ in range(runs):
        for c in cols:
            binary = binaries.get(c, portable)
            isa = c.split(", ")[1] if ", " in c else None
            t, w, k = run(binary, scene, isa)
            cpu[c].append(t)
            wall[c].append(w)
            if c == "portable":
                kind = k
    print(f"| {os.path.basename(scene)} | {kind} | " + " | ".join(cell(cpu[c]) for c in cols) +
          f" | {ratio(cpu['native'], cpu['portable'])} | "
          f"{ratio(wall['native'], wall['portable'])} |" +
          (f" {ratio(cpu['baseline'], cpu['portable'])} | {ratio(wall['baseline'], wall['portable'])} |"
           if baseline else ""))
PYEOF
mv "$out/isa.md.tmp" "$out/isa.md"
cat "$out/isa.md"
