# Shared helpers for the benchmark scripts. Source it; needs $ROWTRACE (the binary).

# Machine description for the tables.
bench_machine() {
  local cpu cores mem
  cpu=$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')
  cores=$(nproc)
  mem=$(free -g | awk '/^Mem:/ {print $2 " GiB"}')
  echo "$cpu, $cores cores, $mem, $(uname -sr), Embree ISA $("$ROWTRACE" info | awk '/^isa/ {print $2}')"
}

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
    times+=("$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["seconds"]["render"])' "$report")")
  done
  rm -f "$report"
  echo "${times[*]}"
}

# bench_median V1 V2 ...
bench_median() {
  python3 -c 'import statistics,sys; print("%.3f" % statistics.median(map(float, sys.argv[1:])))' "$@"
}
