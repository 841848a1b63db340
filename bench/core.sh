#!/usr/bin/env bash
# Render time of the built-in scenes on one thread and on all threads: the table of
# docs/bench/core.md. Usage: bench/core.sh BUILD [--quick] [--out DIR] (--quick: 3 runs, not 5)
set -euo pipefail
cd "$(dirname "$0")/.."
source bench/lib.sh
bench_args docs/bench "$@"
RUNS=5
((quick)) && RUNS=3
out=$out/core.md
threads=$(nproc)
{
  echo "## Render time, single process"
  echo
  echo "Machine: $(bench_machine). Median of $RUNS runs each; render time from the"
  echo "report (\`seconds.render\`: tracing only, no start-up or file writing), \`--aa 4\`."
  echo "Produced by \`bench/core.sh\` on $(date -u +%Y-%m-%d)."
  echo
  echo "| scene | size | threads | median s | runs (s) | Mrays/s |"
  echo "| --- | --- | ---: | ---: | --- | ---: |"
  for scene in whitted sphereflake; do
    for size in 600x600 1800x1200; do
      for t in 1 "$threads"; do
        times=$(bench_render_seconds "$RUNS" "$scene" --size "$size" --aa 4 --threads "$t")
        med=$(bench_median $times)
        report=$(mktemp --suffix=.json)
        "$ROWTRACE" render "$scene" --size "$size" --aa 4 --threads "$t" --quiet --no-image --report "$report"
        rays=$(bench_field "$report" '["rays"]')
        rm -f "$report"
        mrays=$("$PY" -c "print('%.1f' % ($rays / $med / 1e6))")
        echo "| $scene | $size | $t | $med | $times | $mrays |"
      done
    done
  done
  echo
  echo "The 2013 paper took 47.7 s for \`whitted\`-like 600x600 with 4x antialiasing on one"
  echo "Xeon 3.2 GHz process, 98.7 s for 1800x1200."
} >"$out.tmp"
mv "$out.tmp" "$out"
cat "$out"
