"""Driver of bench/shaped-link.sh's report: medians of the shaped runs against unshaped,
and `rowtrace simulate` predictions for each. Writes docs/bench/shaped-link.md and
docs/figures/shaped-link.png; exits 3 when a prediction misses by more than 15 %."""
import csv
import json
import statistics
import subprocess
import sys

rowtrace, out, rtt_ms, machine, size, runs = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4], sys.argv[5], sys.argv[6]
rows = list(csv.DictReader(open(out + "/runs.csv")))
times = {}
bpp = {}
for r in rows:
    key = (r["rate"], r["schedule"], r["wire"])
    times.setdefault(key, []).append(float(r["render_s"]))
    bpp[key] = float(r["wire_bytes_per_pixel"])
one = statistics.median(times[("one", "one", "png")])
rates = [r for r in ["none", "1gbit", "100mbit", "20mbit"] if any(k[0] == r for k in times)]
schedules = ["paper", "interleaved", "dynamic"]
wires = ["png", "rgb8", "float", "raw"]
BITS = {"none": 10e9, "1gbit": 1e9, "100mbit": 100e6, "20mbit": 20e6}
latency_us = max(rtt_ms * 1000 / 2, 1.0)


def predict(rate, schedule, wire, cost_scale):
    network = ("10gbit" if rate == "none" else rate) + ",%.0fus" % latency_us
    cmd = [rowtrace, "simulate", "--profile", "%s/profile-%s.csv" % (out, wire), "--network", network,
           "--workers", "3", "--schedule", schedule, "--cores-per-node", "1", "--ranks-per-node", "1",
           "--threads", "1", "--cost-scale", "%g" % cost_scale, "--json"]
    res = subprocess.run(cmd, capture_output=True, text=True, check=True)
    return json.loads(res.stdout)[0]["seconds"]


# The three hosts share this machine's 2 cores, which the model cannot say (it gives each
# host its own): each schedule's band costs are scaled so that its unshaped runs, all
# wires together, are predicted as measured (the median of measured / predicted), and the
# shaped runs are then predicted with that scale.
def calibrated_scale(schedule):
    scale = 1.0
    for _ in range(3):
        ratios = [t / predict("none", schedule, w, scale) for w in wires for t in times.get(("none", schedule, w), [])]
        scale *= statistics.median(ratios)
    return scale


lines = []
p = lines.append
p("## Rank 0's link, shaped")
p("")
p("Machine: %s. Three hosts as network namespaces on one bridge, OpenMPI over TCP; the switch "
  "port towards rank 0 shaped by `tc qdisc ... tbf rate RATE burst 64kb latency 100ms`. "
  "`whitted` %s `--aa 4`, one thread per rank, PNG output, every file byte-identical to one "
  "process's. Median render seconds of %s runs (all runs listed), the configurations taken in "
  "turn within each run; one process with one thread takes %.3f s. *bytes/px*: bytes the "
  "workers sent per pixel they rendered. *predicted*: `rowtrace simulate --network RATE,%.0fus` "
  "(half the measured round trip) from a one-thread profile of the same wire. The three hosts "
  "share this machine's 2 cores, which the model cannot express, so each schedule's band costs "
  "are scaled (*cpu scale*) until its unshaped runs, all wires together, are predicted as "
  "measured; every shaped run is then a prediction. Unshaped is modelled as 10 Gbit/s. "
  "`bench/shaped-link.sh`." % (
      machine, size, runs, one, latency_us))
p("")
p("| link | schedule | wire | bytes/px | render s | all runs | / unshaped | cpu scale | predicted s | error |")
p("| --- | --- | --- | ---: | ---: | --- | ---: | ---: | ---: | ---: |")
scales = {}
for s_ in schedules:
    scale = calibrated_scale(s_)
    for w in wires:
        scales[(s_, w)] = scale
worst = 0.0
results = []
for rate in rates:
    for schedule in schedules:
        for wire in wires:
            key = (rate, schedule, wire)
            if key not in times:
                continue
            med = statistics.median(times[key])
            base = statistics.median(times[("none", schedule, wire)])
            pred = predict(rate, schedule, wire, scales[(schedule, wire)])
            err = (pred - med) / med
            if rate != "none":
                worst = max(worst, abs(err))
            results.append({"rate": rate, "bits": BITS[rate], "schedule": schedule, "wire": wire, "seconds": med,
                            "runs": times[key],
                            "ratio": med / base, "predicted": pred, "speedup": one / med})
            p("| %s | %s | %s | %.3f | %.3f | %s | %.2fx | %.2f | %.3f | %+.0f %% |" % (
                "unshaped" if rate == "none" else rate, schedule, wire, bpp[key], med,
                " ".join("%.3f" % t for t in times[key]), med / base, scales[(schedule, wire)], pred, 100 * err))
p("")
shaped = [r for r in results if r["rate"] != "none"]
within = sum(1 for r in shaped if abs(r["predicted"] - r["seconds"]) <= 0.15 * r["seconds"])
p("Shaped runs predicted within 15 %%: %d of %d; largest error %.0f %%." % (within, len(shaped), 100 * worst))
open(out + "/results.json", "w").write(json.dumps(results, indent=1))
open("docs/bench/shaped-link.md", "w").write("\n".join(lines) + "\n")

try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=120)
    colours = {"paper": "C0", "interleaved": "C1", "dynamic": "C2"}
    for schedule in schedules:
        for wire, style in [("png", "-"), ("raw", "--")]:
            rs = sorted((r for r in results if r["schedule"] == schedule and r["wire"] == wire), key=lambda r: r["bits"])
            if rs:
                ax.plot([r["bits"] / 1e6 for r in rs], [r["speedup"] for r in rs], style, marker="o",
                        color=colours[schedule], label="%s, --wire %s" % (schedule, wire))
    ax.set_xscale("log")
    ax.set_xlabel("rank 0's link, Mbit/s (10 000: unshaped)")
    ax.set_ylabel("speed-up over one process")
    ax.set_title("whitted %s --aa 4, 3 ranks of one thread on 2 cores" % size, fontsize=9)
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig("docs/figures/shaped-link.png")
except ImportError:
    print("shaped_link_report.py: no matplotlib, no figure (Debian python3-matplotlib)", file=sys.stderr)
print("\n".join(lines))
sys.exit(3 if worst > 0.15 else 0)
