#include "cli/simulate_command.h"

#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>

#include "cli/number_options.h"
#include "core/error.h"
#include "core/interrupt_cleanup.h"
#include "core/text.h"
#include "image/image_io.h"
#include "sim/report.h"
#include "sim/sim.h"

namespace rowtrace {
namespace {

// Drawn by Debian's matplotlib: /usr/bin/python3 has it, a python3 earlier on PATH may not.
// It exits 3 without matplotlib, 4 when drawing fails, each with one line on stderr.
constexpr const char* kPlotScript = R"PY(
import json, sys
try:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError as e:
    print(e, file=sys.stderr)
    sys.exit(3)
def draw():
    data = json.load(open(sys.argv[1]))
    runs = data["runs"]
    fig, ax = plt.subplots(figsize=(7, 4.5), dpi=120)
    top = 1
    for schedule in ["paper", "interleaved", "dynamic"]:
        rs = [r for r in runs if r["schedule"] == schedule]
        if not rs:
            continue
        ax.plot([r["workers"] for r in rs], [r["speedup"] for r in rs], label=schedule, marker="." if len(rs) < 40 else None)
        top = max(top, max(r["workers"] * r["threads"] for r in rs))
    ws = sorted({r["workers"] for r in runs})
    threads = runs[0]["threads"]
    ax.plot(ws, [w * threads for w in ws], color="0.7", linestyle="--", linewidth=1, label="ideal (every thread busy)")
    ax.set_xlabel("MPI ranks (workers, rank 0 included)")
    ax.set_ylabel("speedup over one thread")
    ax.set_title(data["title"], fontsize=9)
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0, top=max(max(r["speedup"] for r in runs) * 1.15, 2))
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(sys.argv[2], format=sys.argv[3])
try:
    draw()
except Exception as e:
    print(str(e).splitlines()[0] if str(e) else type(e).__name__, file=sys.stderr)
    sys.exit(4)
)PY";

std::string TempFile(const char* suffix_hint, const std::string& contents) {
  std::string path = std::string("/tmp/rowtrace-sim-") + suffix_hint + "-XXXXXX";
  const int fd = mkstemp(path.data());
  if (fd < 0) throw RuntimeFailure("cannot create a temporary file for the plot");
  const ssize_t n = write(fd, contents.data(), contents.size());
  close(fd);
  if (n != static_cast<ssize_t>(contents.size())) throw RuntimeFailure("cannot write " + path);
  return path;
}

// The plot's format, from its extension; empty if matplotlib is not asked for it here.
std::string PlotFormat(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == "png" || ext == "svg" || ext == "pdf" ? ext : "";
}

// Drawn into a temporary file beside `path`, renamed over it once whole.
void Plot(const std::string& path, const std::string& title, const nlohmann::ordered_json& runs) {
  const char* env = std::getenv("ROWTRACE_PYTHON");
  const std::string python = env && *env ? env : "/usr/bin/python3";
  nlohmann::ordered_json data;
  data["title"] = title;
  data["runs"] = runs;
  const std::string script = TempFile("plot", kPlotScript);
  const std::string json =
      TempFile("data", data.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace));
  const std::string said = TempFile("stderr", "");
  const std::string tmp = TempPathFor(path);
  RemovedIfInterrupted guard(tmp);
  const std::string cmd = ShellQuoted(python) + " " + ShellQuoted(script) + " " +
                          ShellQuoted(json) + " " + ShellQuoted(tmp) + " " + PlotFormat(path) +
                          " 2>" + ShellQuoted(said);
  const int status = std::system(cmd.c_str());
  const std::string line = FirstLineOf(said);
  for (const std::string& f : {script, json, said}) std::remove(f.c_str());
  const int rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (rc == 0 && std::rename(tmp.c_str(), path.c_str()) == 0) return;
  std::remove(tmp.c_str());
  if (rc == 0) throw RuntimeFailure("--plot " + path + ": cannot write: " + std::strerror(errno));
  if (rc == 3)
    throw RuntimeFailure("--plot: " + python +
                         " has no matplotlib (Debian python3-matplotlib; ROWTRACE_PYTHON picks "
                         "another python)");
  throw RuntimeFailure("--plot " + path + ": " + python + " could not draw it" +
                       (line.empty() ? "" : ": " + Printable(line)));
}

}  // namespace

void AddSimulateOptions(CLI::App& app, SimulateOptions& o) {
  AddFileOption(app, "--profile", o.profile,
                "Per-band render times from `rowtrace render --profile`")
      ->required();
  AddWholeOption(app, "--width", o.width, 1, 32768,
                 "Image width in pixels, for the size of raw bands (default: the profile's)");
  app.add_option(
         "--network", o.network,
         "Link between nodes: local|1gbe|10gbe|ib100, or BANDWIDTH[,LATENCY] such as 100mbit,200us")
      ->capture_default_str();
  AddRealOption(app, "--latency-us", o.latency_us, 0, 1e7, false,
                "Override the preset's one-way latency, microseconds");
  AddRealOption(app, "--bandwidth-mbs", o.bandwidth_mbs, 0, 1e7, true,
                "Override the preset's bandwidth, MB/s");
  AddRealOption(app, "--message-us", o.message_us, 0, 1e7, false,
                "Override the preset's cost per message at each end, microseconds");
  app.add_option("--workers", o.workers, "MPI ranks to model, rank 0 included: N, A-B or a list")
      ->capture_default_str();
  AddWholeOption(app, "--cores-per-node", o.cores_per_node, 1, 4096, "Cores of each node");
  AddWholeOption(app, "--ranks-per-node", o.ranks_per_node, 1, 4096,
                 "Ranks placed on each node (default: one per core)");
  AddWholeOption(app, "--threads", o.threads, 1, 4096,
                 "Render threads per rank (default: the node's cores over its ranks)");
  app.add_option("--schedule", o.schedule, "paper|interleaved|dynamic|all")->capture_default_str();
  AddRealOption(app, "--cost-scale", o.cost_scale, 0, 1e6, true,
                "Multiply every band's cost (a slower or faster CPU)")
      ->excludes(AddRealOption(
          app, "--serial-seconds", o.serial_seconds, 0, 1e9, true,
          "Scale the costs so that one thread takes this long (47.7 for the paper's 600x600)"));
  AddRealOption(
      app, "--poll-us", o.poll_us, 0, 1e7, false,
      "Mean delay before a main loop notices a message (default: as rowtrace's loops look)");
  app.add_flag("--origins", o.origins,
               "Rows carry the traced-pixel map (--traced-map, --checkpoint)");
  app.add_flag(
      "--raw-bands", o.raw_bands,
      "Bands weigh 12 bytes a pixel (--wire raw) instead of the bytes the profile measured");
  app.add_flag("--json", o.json,
               "Print one JSON record per schedule and rank count instead of the table");
  app.add_option(
      "--plot", o.plot,
      "Write speedup against ranks per schedule to this .png, .svg or .pdf file (matplotlib)");
}

int RunSimulate(const SimulateOptions& o) {
  using namespace sim;
  const Profile profile = ReadProfile(o.profile);
  Config base;
  base.network = ParseOptionText("--network", [&] { return NetworkPreset(o.network); });
  if (o.latency_us) base.network.latency = *o.latency_us * 1e-6;
  if (o.bandwidth_mbs) base.network.bandwidth = *o.bandwidth_mbs * 1e6;
  if (o.message_us) base.network.per_message = *o.message_us * 1e-6;
  base.local = NetworkPreset("local");
  base.cores_per_node = o.cores_per_node;
  base.ranks_per_node = o.ranks_per_node.value_or(o.cores_per_node);
  base.threads = o.threads.value_or(std::max(1, base.cores_per_node / base.ranks_per_node));
  base.width = o.width.value_or(profile.width);
  if (base.width < 1)
    throw UsageError("--width: " + o.profile +
                     " does not say how wide the image is; pass the render's width");
  if (profile.Total() <= 0) throw InputError(o.profile + ": every band took 0 s");
  if (!std::isfinite(profile.Total()))
    throw InputError(o.profile + ": the bands' seconds add up to more than a number holds");
  base.cost_scale =
      o.serial_seconds ? *o.serial_seconds / profile.Total() : o.cost_scale.value_or(1);
  if (o.poll_us) base.poll = base.worker_poll = *o.poll_us * 1e-6;
  base.origins = o.origins;
  base.raw_bands = o.raw_bands || profile.bytes.empty();
  std::vector<Schedule> schedules;
  if (o.schedule == "all")
    schedules = {Schedule::kPaper, Schedule::kInterleaved, Schedule::kDynamic};
  else
    schedules = {ParseOptionText("--schedule", [&] { return ParseSchedule(o.schedule); })};
  const std::vector<int> workers =
      ParseOptionText("--workers", [&] { return ParseWorkers(o.workers); });
  if (!o.plot.empty()) {
    if (PlotFormat(o.plot).empty())
      throw UsageError("--plot " + o.plot + ": expected a .png, .svg or .pdf file name");
    CheckOutputPath(o.plot);
  }

  std::map<Schedule, std::vector<SimRun>> runs;
  nlohmann::ordered_json records = nlohmann::ordered_json::array();
  for (Schedule schedule : schedules)
    for (int w : workers) {
      SimRun run;
      run.config = base;
      run.config.schedule = schedule;
      run.config.ranks = w;
      run.result = Simulate(profile, run.config);
      records.push_back(ToJson(run));
      runs[schedule].push_back(std::move(run));
    }

  char title[400];
  std::snprintf(title, sizeof title,
                "%s: %zu bands, %d px rows, %.3f s on one thread, %s\n%s (%.1f us, %.0f MB/s); %d "
                "cores/node, "
                "%d ranks/node, %d thread%s/rank",
                o.profile.substr(o.profile.find_last_of('/') + 1).c_str(), profile.seconds.size(),
                base.width, profile.Total() * base.cost_scale,
                base.raw_bands ? "raw bands" : ("wire " + profile.wire).c_str(),
                base.network.name.c_str(), base.network.latency * 1e6, base.network.bandwidth / 1e6,
                base.cores_per_node, base.ranks_per_node, base.threads,
                base.threads == 1 ? "" : "s");
  std::vector<std::string> summary;
  for (Schedule schedule : schedules) summary.push_back(Describe(Summarise(runs[schedule])));

  if (o.json) {
    std::printf("%s\n",
                records.dump(2, ' ', false, nlohmann::json::error_handler_t::replace).c_str());
    for (const std::string& line : summary) std::fprintf(stderr, "%s\n", line.c_str());
  } else {
    std::string heading = title;
    heading[heading.find('\n')] = ';';
    std::printf("# %s\n", heading.c_str());
    std::printf("%-11s %7s %5s %10s %8s %6s %6s  %s\n", "schedule", "workers", "nodes", "seconds",
                "speedup", "eff", "link", "limit");
    for (Schedule schedule : schedules)
      for (const SimRun& run : runs[schedule])
        std::printf("%-11s %7d %5d %10.4f %8.2f %5.1f%% %5.1f%%  %s%s\n",
                    ToString(schedule).c_str(), run.config.ranks, run.result.nodes,
                    run.result.seconds, run.result.speedup, 100 * run.result.efficiency,
                    100 * run.result.link_utilisation, run.result.limit.c_str(),
                    run.result.oversubscribed ? " (oversubscribed)" : "");
    std::printf("\n");
    for (const std::string& line : summary) std::printf("%s\n", line.c_str());
  }
  if (!o.plot.empty()) Plot(o.plot, title, records);
  return 0;
}

}  // namespace rowtrace
