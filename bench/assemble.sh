#!/usr/bin/env bash
# Assembles docs/benchmarks.md from the sections the benchmark scripts write under
# docs/bench/; run by `make bench` and `make bench-peers` after their scripts.
set -euo pipefail
cd "$(dirname "$0")/.."
{
  echo "# Benchmarks"
  echo
  echo "Written by \`make bench\` (\`bench/run-benchmarks.sh\`) and \`make bench-peers\`; each"
  echo "section by its own script, which its heading names. This machine is shared and"
  echo "noisy: medians, with the runs listed where there are several."
  for section in core embree isa interp quality guard scaling paper simulate wire shaped-link load animation animation-mesh tachyon tachyon-mpi sampled peers peers-quality decisions; do
    if [[ ! -f docs/bench/$section.md ]]; then
      echo "assemble.sh: no docs/bench/$section.md yet; its section is left out" >&2
      continue
    fi
    echo
    cat "docs/bench/$section.md"
  done
} >docs/benchmarks.md.tmp && mv docs/benchmarks.md.tmp docs/benchmarks.md
echo "wrote docs/benchmarks.md" >&2
