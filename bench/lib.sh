# Shared by the benchmark scripts (source it after `cd` to the repository root); the
# facts themselves live in bench/common.py, for the Python drivers too.
PY=/usr/bin/python3
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
mapfile -t MPIRUN < <("$PY" bench/common.py mpirun)

# bench_args DEFAULT_OUT "$@": the arguments every script takes, BUILD [--quick] [--out DIR].
# Sets build, ROWTRACE (absolute), quick (0 or 1) and out (created). A script with options
# of its own names them first in bench_options (each takes a value): bench_opt[--name]
# then holds the value given.
declare -A bench_opt
bench_options=()
bench_args() {
  out=$1
  shift
  build=${1:-}
  [[ -n $build && $build != --* ]] || { echo "usage: $0 BUILD [--quick] [--out DIR]" >&2; exit 2; }
  shift
  quick=0
  while [[ $# -gt 0 ]]; do
    case $1 in
      --quick) quick=1 ;;
      --out) out=${2:?--out needs a folder}; shift ;;
      *)
        if [[ " ${bench_options[*]} " == *" $1 "* && $# -ge 2 ]]; then
          bench_opt[$1]=$2
          shift
        else
          echo "$0: unknown option $1 (usage: $0 BUILD [--quick] [--out DIR] ${bench_options[*]/%/ V})" >&2
          exit 2
        fi ;;
    esac
    shift
  done
  ROWTRACE=$(realpath "$build/rowtrace" 2>/dev/null) && [[ -x $ROWTRACE ]] ||
    { echo "$0: no $build/rowtrace: build first (make build)" >&2; exit 2; }
  export ROWTRACE
  mkdir -p "$out"
}

# Machine description for the tables.
bench_machine() { "$PY" bench/common.py machine "$ROWTRACE"; }

# bench_render_seconds RUNS ARGS...: renders RUNS times, prints every run's render
# seconds (from the report) on one line.
bench_render_seconds() {
  local runs=$1
  shift
  local report
  report=$(mktemp --suffix=.json)
  local times=()
  for ((i = 0; i < runs; i++)); do
    "$ROWTRACE" render "$@" --quiet --no-image --report "$report" || { rm -f "$report"; return 1; }
    times+=("$(bench_field "$report" '["seconds"]["render"]')")
  done
  rm -f "$report"
  echo "${times[*]}"
}

# bench_field REPORT '["key"]...': one value of a JSON file.
bench_field() { "$PY" -c "import json,sys; print(json.load(open(sys.argv[1]))$2)" "$1"; }

# bench_median V1 V2 ...
bench_median() {
  "$PY" -c 'import statistics,sys; print("%.3f" % statistics.median(map(float, sys.argv[1:])))' "$@"
}
