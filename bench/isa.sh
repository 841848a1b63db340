#!/usr/bin/env bash
# The portable build (baseline x86-64, the flat kernels chosen at run time) against a
# -DROWTRACE_NATIVE=ON build, and each ISA the CPU runs forced by ROWTRACE_ISA: one
# thread, 1200x1200 --aa 4, runs alternating between the binaries. docs/bench/isa.md.
# Usage: bench/isa.sh BUILD [--quick] [--out DIR] [--native NATIVE_BUILD] [--runs N]
# Without --native the native build is made beside BUILD, in BUILD-native.
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/lib.sh
bench_options=(--native --runs)
bench_args docs/bench "$@"
native=${bench_opt[--native]:-}
if [[ -z $native ]]; then
  native=$build-native
  cmake -S . -B "$native" -G Ninja -DCMAKE_BUILD_TYPE=Release -DROWTRACE_NATIVE=ON >/dev/null
  cmake --build "$native" --target rowtrace >/dev/null
fi
[[ -x $native/rowtrace ]] || { echo "$0: no $native/rowtrace" >&2; exit 2; }
runs=${bench_opt[--runs]:-5}
size=1200x1200
((quick)) && runs=3 size=600x600
"$PY" - "$(realpath "$native/rowtrace")" "$ROWTRACE" "$runs" "$size" "$(bench_machine)" \
  "$(date -u +%Y-%m-%d)" >"$out/isa.md.tmp" <<'PYEOF'
import os
import subprocess
import sys
sys.path.insert(0, "bench")
import common  # noqa: E402

native, portable, runs, size, machine, date = sys.argv[1:]
runs = int(runs)
scenes = ["whitted", "scenes/spd/balls-4.nff", "scenes/spd/teapot-3.nff"]
info = subprocess.run([portable, "info"], capture_output=True, text=True, check=True).stdout
isas = next(l for l in info.splitlines() if l.startswith("cpu")).split("runs ")[1].split(";")[0]
isas = [i.strip() for i in isas.split(",")]


def seconds(binary, scene, isa=None):
    common.ENV.pop("ROWTRACE_ISA", None)
    if isa:
        common.ENV["ROWTRACE_ISA"] = isa
    report = common.render(binary, [scene, "--size", size, "--aa", "4", "--threads", "1"])
    if isa and report["isa"] != isa:
        sys.exit(f"{binary} ran {report['isa']}, not the {isa} forced")
    return report["seconds"]["render"], report["intersector"]


def cell(values):
    m, n = common.median_and_min(values)
    return f"{m:.3f} ({n:.3f})"


print("## Portable build with ISA dispatch against a native build\n")
print(f"`bench/isa.sh`, {date}: {machine}. One thread, {size} `--aa 4`, {runs} runs of each "
      "binary, alternating; render seconds, median (minimum). Native: `-DROWTRACE_NATIVE=ON` "
      "(all code `-march=native`); portable: the default build (baseline x86-64, the flat "
      "kernels chosen at start-up). The ISA columns force the portable build's ISA.\n")
cols = ["native", "portable"] + [f"portable, {i}" for i in isas]
print("| scene | intersector | " + " | ".join(cols) + " | portable/native median | min |")
print("| --- | --- |" + " ---: |" * (len(cols) + 2))
for scene in scenes:
    times = {c: [] for c in cols}
    kind = "?"
    for _ in range(runs):
        times["native"].append(seconds(native, scene)[0])
        t, kind = seconds(portable, scene)
        times["portable"].append(t)
        for i in isas:
            times[f"portable, {i}"].append(seconds(portable, scene, i)[0])
    (mn, nn), (mp, np_) = (common.median_and_min(times[c]) for c in ("native", "portable"))
    print(f"| {os.path.basename(scene)} | {kind} | " + " | ".join(cell(times[c]) for c in cols) +
          f" | {mp / mn:.3f} | {np_ / nn:.3f} |")
PYEOF
mv "$out/isa.md.tmp" "$out/isa.md"
cat "$out/isa.md"
