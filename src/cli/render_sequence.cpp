#include "cli/render_sequence.h"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "accel/accel.h"
#include "accel/parallel.h"
#include "cli/render_report.h"
#include "cluster/cluster.h"
#include "cluster/frame.h"
#include "cluster/journal.h"
#include "cluster/scene_hash.h"
#include "core/error.h"
#include "core/fnv1a.h"
#include "core/interrupt_cleanup.h"
#include "core/numbers.h"
#include "core/progress.h"
#include "core/text.h"
#include "image/image_io.h"
#include "render/renderer.h"

namespace rowtrace {

namespace {

// Where the frame number goes in a pattern: [begin, end) of the conversion, its width
// and whether it pads with zeros. begin is npos when there is none.
struct Conversion {
  size_t begin = std::string::npos, end = 0;
  int width = 0;
  bool zero = false;
};

Conversion FindConversion(const std::string& path) {
  Conversion found;
  for (size_t i = 0; i < path.size(); ++i) {
    if (path[i] != '%') continue;
    if (i + 1 < path.size() && path[i + 1] == '%') {
      ++i;
      continue;
    }
    Conversion c;
    c.begin = i;
    size_t j = i + 1;
    if (j < path.size() && path[j] == '0') c.zero = true, ++j;
    while (j < path.size() && std::isdigit(static_cast<unsigned char>(path[j])) && c.width < 100)
      c.width = c.width * 10 + (path[j++] - '0');
    if (j >= path.size() || path[j] != 'd' || c.width > 16)
      throw UsageError("-o " + path +
                       ": a frame pattern takes one %d, %4d or %04d (write %% for a percent sign)");
    c.end = j + 1;
    if (found.begin != std::string::npos)
      throw UsageError("-o " + path + ": more than one frame number conversion in the pattern");
    found = c;
    i = j;
  }
  return found;
}

std::string Unescape(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    out += s[i];
    if (s[i] == '%' && i + 1 < s.size() && s[i + 1] == '%') ++i;
  }
  return out;
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

int ParseFrameNumber(const std::string& text, const std::string& all) {
  int v = 0;
  if (!ParseInt(text, &v) || v < 0)
    throw UsageError("--frames: expected all, K or A-B (frame numbers from 1), not " + Quoted(all));
  return v;
}

// The frame log beside a sequence's row journal: a header, then "done K" for each frame
// whose file is written.
std::string FramesLogPath(const std::string& checkpoint) { return checkpoint + ".frames"; }

std::string SequenceHeader(const SequenceJob& job) {
  char hash[32];
  const std::string animation = EncodeAnimation(*job.animation);
  std::snprintf(hash, sizeof hash, "%016llx",
                static_cast<unsigned long long>(Fnv1a(animation.data(), animation.size())));
  return "rowtrace-frames 1\nsettings=" + SettingsLine(job.settings, HashScene(*job.base)) +
         " animation=" + hash + "\n";
}

std::set<int> ReadFramesLog(const std::string& path, const std::string& header) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw UsageError("--resume: " + path + ": no frame log of a sequence to resume");
  std::stringstream text;
  text << in.rdbuf();
  const std::string all = text.str();
  if (all.compare(0, header.size(), header) != 0)
    throw UsageError("--resume: " + path +
                     " was written for another scene, animation or settings than this render");
  std::set<int> done;
  std::istringstream lines(all.substr(header.size()));
  std::string word;
  int frame = 0;
  while (lines >> word >> frame)
    if (word == "done") done.insert(frame);
  return done;
}

// The first line ffmpeg wrote to `log` (the cause; later lines tell what it stopped),
// without the "[libx264 @ 0x...] " of its source, fit for a one-line message; empty if none.
std::string FfmpegComplaint(const std::string& log) {
  std::string first = FirstLineOf(log);
  if (first.size() > 1 && first[0] == '[') {
    const size_t at = first.find(" @ "), close = first.find("] ");
    if (at != std::string::npos && close != std::string::npos && at < close)
      first = first.substr(1, at - 1) + ": " + first.substr(close + 2);
  }
  return Printable(first);
}

// Writes finished frames in the order given, on a thread of its own: image files, or
// raw 8-bit frames into ffmpeg's pipe. Then records each frame in the frame log.
class FrameWriter {
 public:
  FrameWriter(const SequencePlan& plan, double fps, std::string frames_log)
      : plan_(plan), fps_(fps), log_path_(std::move(frames_log)) {
    thread_ = std::thread([this] { Run(); });
  }
  ~FrameWriter() { Finish(); }

  // Waits while a few frames are queued already, so memory stays bounded.
  void Push(int frame, FramePixels pixels) {
    std::unique_lock<std::mutex> lock(mutex_);
    room_.wait(lock, [this] { return queue_.size() < kMaxQueued; });
    queue_.emplace_back(frame, std::move(pixels));
    wake_.notify_all();
  }

  // Waits for every frame to be written; returns the first failure, or empty.
  std::string Finish() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    if (thread_.joinable()) thread_.join();
    if (!unsynced_.empty() && error_.empty()) {
      const double t = WallSeconds();
      try {
        SyncFolder(unsynced_);
      } catch (const Error& e) {
        error_ = e.what();
      }
      unsynced_.clear();
      busy_ += WallSeconds() - t;
    }
    if (video_) {
      const int status = pclose(video_);
      video_ = nullptr;
      // ffmpeg's own words, when it fails, go into the one error line.
      if (status != 0 || !error_.empty()) {
        const std::string said = FfmpegComplaint(ffmpeg_log_);
        if (!said.empty())
          error_ = plan_.output + ": ffmpeg failed: " + said;
        else if (error_.empty())
          error_ = plan_.output + ": ffmpeg failed";
      }
      std::error_code ec;
      if (error_.empty()) {
        std::filesystem::rename(plan_.output + ".part", plan_.output, ec);
        if (ec) error_ = plan_.output + ": " + ec.message();
      } else {
        std::filesystem::remove(plan_.output + ".part", ec);
      }
      std::filesystem::remove(ffmpeg_log_, ec);
      part_guard_.reset();
      log_guard_.reset();
    }
    return error_;
  }
  double busy_seconds() const { return busy_; }
  // The first failure so far, or empty; the render need not go on after one.
  std::string failure() {
    std::lock_guard<std::mutex> lock(mutex_);
    return error_;
  }

 private:
  static constexpr size_t kMaxQueued = 4;

  void Run() {
    for (;;) {
      std::pair<int, FramePixels> item;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [this] { return stop_ || !queue_.empty(); });
        if (queue_.empty()) return;
        item = std::move(queue_.front());
        queue_.pop_front();
        room_.notify_all();
      }
      const double t = WallSeconds();
      try {
        if (failure().empty()) Write(item.first, item.second);
      } catch (const Error& e) {
        std::lock_guard<std::mutex> lock(mutex_);
        error_ = e.what();
      }
      busy_ += WallSeconds() - t;
    }
  }

  void Write(int frame, const FramePixels& pixels) {
    if (plan_.video) {
      WriteVideoFrame(pixels);
    } else if (!plan_.output.empty()) {
      // A frame the frame log will record must be on the disk first; without a log the
      // frames are made durable together at the end, as one sync rather than one a frame.
      const std::string path = FramePath(plan_.output, frame);
      const bool durable = !log_path_.empty();
      WriteImage(path, pixels, durable);
      if (!durable) unsynced_ = path;
    }
    if (!log_path_.empty()) {
      std::ofstream log(log_path_, std::ios::app);
      log << "done " << frame << "\n";
      log.flush();
      if (!log) throw RuntimeFailure(log_path_ + ": cannot record frame " + std::to_string(frame));
    }
  }

  void WriteVideoFrame(const FramePixels& pixels) {
    if (!pixels.AllHave(kBandDisplay))
      throw RuntimeFailure(plan_.output + ": a frame arrived without its 8-bit rows");
    if (!video_) {
      const bool webm = Lower(std::filesystem::path(plan_.output).extension().string()) == ".webm";
      char head[256];
      std::snprintf(head, sizeof head,
                    " -hide_banner -loglevel error -y -f rawvideo -pix_fmt rgb24 -s %dx%d "
                    "-framerate %.9g -i - -vf 'pad=ceil(iw/2)*2:ceil(ih/2)*2' ",
                    pixels.width, pixels.height, fps_);
      const std::string codec = webm ? "-c:v libvpx-vp9 -b:v 0 -crf 32 -f webm "
                                     : "-c:v libx264 -pix_fmt yuv420p -f mp4 ";
      ffmpeg_log_ = plan_.output + ".part.log";
      part_guard_ = std::make_unique<RemovedIfInterrupted>(plan_.output + ".part");
      log_guard_ = std::make_unique<RemovedIfInterrupted>(ffmpeg_log_);
      const std::string command = ShellQuoted(FindFfmpeg()) + head + codec +
                                  ShellQuoted(plan_.output + ".part") + " 2>" +
                                  ShellQuoted(ffmpeg_log_);
      video_ = popen(command.c_str(), "w");
      if (!video_) throw RuntimeFailure(plan_.output + ": cannot start ffmpeg");
    }
    const size_t bytes = pixels.display.size();
    if (std::fwrite(pixels.display.data(), 1, bytes, video_) != bytes)
      throw RuntimeFailure(plan_.output + ": ffmpeg stopped taking frames");
  }

  const SequencePlan& plan_;
  double fps_;
  std::string log_path_;
  std::mutex mutex_;
  std::condition_variable wake_, room_;
  std::deque<std::pair<int, FramePixels>> queue_;
  bool stop_ = false;
  std::string error_;
  FILE* video_ = nullptr;
  std::string ffmpeg_log_;  // ffmpeg's stderr, beside the video
  std::unique_ptr<RemovedIfInterrupted> part_guard_, log_guard_;
  std::string unsynced_;  // a frame written without its sync, or empty
  double busy_ = 0;
  std::thread thread_;
};

constexpr int kBetweenFramesSleepUs = 100;

struct FrameTiming {
  int frame = 0;
  double wall = 0;     // from the frame's scene to its pixels on the root
  double build = 0;    // the frame's acceleration structure
  double render = 0;   // RenderFrame's own render time
  double startup = 0;  // RenderFrame's set-up (the ranks' check-in)
  uint64_t rays = 0;
  int resumed_rows = 0;
};

// The frames' list, the same on every rank: the root's.
void ShareFrames(Cluster& cluster, std::vector<int>* todo) {
  std::string bytes(reinterpret_cast<const char*>(todo->data()), todo->size() * sizeof(int));
  cluster.ShareBytes(&bytes);
  todo->assign(bytes.size() / sizeof(int), 0);
  if (!todo->empty()) std::memcpy(todo->data(), bytes.data(), todo->size() * sizeof(int));
}

// The base scene and the animation, what HashFrame starts from.
uint64_t SequenceHash(const SequenceJob& job, uint64_t base_hash) {
  const std::string animation = EncodeAnimation(*job.animation);
  return Fnv1a(animation.data(), animation.size(), base_hash);
}
uint64_t FrameSceneHash(const SequenceJob& job, uint64_t sequence_hash, const Scene& scene,
                        int frame) {
  return HashFrame(sequence_hash, frame, scene, ObjectTransformsAtFrame(*job.animation, frame));
}

// The frame whose rows the journal holds goes first, so that no other frame's journal
// replaces them.
void ResumableFrameFirst(const RenderOptions& o, const SequenceJob& job, uint64_t sequence_hash,
                         std::vector<int>* todo) {
  if (!o.resume || todo->empty()) return;
  const std::string held = JournalSettingsAt(o.checkpoint);
  if (held.empty()) return;
  for (size_t i = 0; i < todo->size(); ++i) {
    const Scene scene = SceneAtFrame(*job.base, *job.animation, (*todo)[i]);
    if (SettingsLine(job.settings, FrameSceneHash(job, sequence_hash, scene, (*todo)[i])) == held) {
      std::rotate(todo->begin(), todo->begin() + static_cast<long>(i),
                  todo->begin() + static_cast<long>(i) + 1);
      return;
    }
  }
}

int BuildThreads(const Cluster& cluster) {
  const int cpus = AllowedCpus();
  return cpus > 0 ? std::max(1, cpus / std::max(1, cluster.ranks_sharing_cpus())) : 0;
}

// A frame's scene, acceleration structure, renderer and bands, built in place (each
// refers to the ones before it).
struct BuiltFrame {
  BuiltFrame(const SequenceJob& job, int frame, const FrameAccels& accels)
      : scene(SceneAtFrame(*job.base, *job.animation, frame)),
        accel(accels.ForFrame(scene, frame)),
        accel_built(WallSeconds()),
        renderer(scene, *accel, job.settings.render),
        bands(renderer, job.settings.interp) {}
  const Scene scene;
  const double accel_begun = WallSeconds();  // initialised before accel, as declared
  const std::shared_ptr<const Accel> accel;
  const double accel_built;
  const Renderer renderer;
  const Interpolator bands;
};

// Frame `frame` of the job, with its own settings line; resumed when the journal holds
// its rows.
SequenceFrame BuildFrame(const SequenceJob& job, int frame, uint64_t sequence_hash,
                         const std::string& journal_held, const FrameAccels& accels) {
  SequenceFrame f;
  f.built_at = WallSeconds();
  auto built = std::make_shared<BuiltFrame>(job, frame, accels);
  f.build_seconds = built->accel_built - built->accel_begun;
  f.bands = &built->bands;
  f.run = job.settings.run;
  f.run.scene_hash = FrameSceneHash(job, sequence_hash, built->scene, frame);
  f.run.settings = SettingsLine(job.settings, f.run.scene_hash);
  f.run.progress = false;
  f.run.resume = !journal_held.empty() && journal_held == f.run.settings;
  f.owner = std::move(built);
  return f;
}

// The sequence as one still render a frame, for the schedules and options that do not
// carry ranks across frames. Returns the exit code of a rank that stopped.
int RenderFrameByFrame(int count, const FrameProvider& frame_at, const FrameSink& frame_done,
                       std::optional<FrameWriter>& writer, Cluster& cluster) {
  for (int i = 0; i < count; ++i) {
    const SequenceFrame built = frame_at(i);
    // The first rank ready for the frame's set-up sleeps until the others are, rather
    // than spin in its collectives on CPUs the others (and the writer) need.
    if (i > 0) cluster.WaitQuietly(kBetweenFramesSleepUs);
    FrameResult frame = RenderFrame(*built.bands, built.run, cluster);
    if (!frame.is_root) {
      if (frame.exit_code) return frame.exit_code;
      continue;
    }
    if (i > 0) frame.startup_seconds -= cluster.startup_seconds();
    frame.rays = frame.stats.rays.Total();
    frame_done(i, built, std::move(frame));
    // A rank that froze after its last band would hang the next frame's set-up.
    if (!writer->failure().empty() || !cluster.frozen().empty()) break;
  }
  return 0;
}

std::string SequenceReportJson(const RenderOptions& o, const SequenceJob& job,
                               const std::vector<FrameTiming>& frames, int ranks, double total,
                               double loaded, double render_span, double write_busy,
                               double shared_build, const char* accel_mode) {
  nlohmann::ordered_json j;
  j["scene"] = o.scene;
  j["width"] = job.settings.render.width;
  j["height"] = job.settings.render.height;
  j["aa"] = job.settings.render.samples_per_pixel;
  j["ranks"] = ranks;
  j["fps"] = job.animation->fps;
  j["output"] = job.plan.output;
  j["accel"] = accel_mode;  // FrameAccels' mode: rebuild, shared or instances
  double render = 0, build = shared_build, wall = 0;
  uint64_t rays = 0;
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const FrameTiming& f : frames) {
    list.push_back({{"frame", f.frame},
                    {"wall_seconds", f.wall},
                    {"build_seconds", f.build},
                    {"render_seconds", f.render},
                    {"setup_seconds", f.startup},
                    {"rays", f.rays},
                    {"resumed_rows", f.resumed_rows}});
    render += f.render;
    build += f.build;
    wall += f.wall;
    rays += f.rays;
  }
  j["totals"] = {{"frames", frames.size()},
                 {"seconds", total},
                 {"load_seconds", loaded},
                 {"frames_wall_seconds", wall},
                 {"render_seconds", render},
                 {"render_span_seconds", render_span},
                 {"build_seconds", build},
                 {"write_busy_seconds", write_busy},
                 {"shared_build_seconds", shared_build},
                 {"rays", rays}};
  j["frames"] = std::move(list);
  // A file name need not be UTF-8: its bad bytes become U+FFFD rather than an exception.
  return j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

// The one line a sequence ends with: frames, wall seconds from the loaded scene, and the
// render span (from the first frame's render to the last frame's last row).
void PrintSummary(const RenderOptions& o, const SequenceJob& job, size_t frames, double seconds,
                  double render_span) {
  std::fprintf(stderr,
               "rendered %zu frame%s of %s (%dx%d) in %.2f s (%.1f ms a frame, %.2f s "
               "rendering)%s%s\n",
               frames, frames == 1 ? "" : "s", o.scene.c_str(), job.settings.render.width,
               job.settings.render.height, seconds, frames == 0 ? 0.0 : 1000 * seconds / frames,
               render_span, job.plan.output.empty() ? "" : " -> ", job.plan.output.c_str());
}

}  // namespace

int RunSequence(const RenderOptions& o, Cluster& cluster, const SequenceJob& job,
                std::vector<int> todo) {
  const uint64_t base_hash = HashScene(*job.base);
  const uint64_t sequence_hash = SequenceHash(job, base_hash);
  if (cluster.is_root()) ResumableFrameFirst(o, job, sequence_hash, &todo);
  ShareFrames(cluster, &todo);
  const bool root = cluster.is_root();
  const double t_loaded = WallSeconds();
  const int height = job.settings.render.height;
  Progress progress("frames", static_cast<int64_t>(todo.size()) * height, root && !o.quiet);
  std::optional<FrameWriter> writer;
  if (root) {
    if (job.plan.video) std::signal(SIGPIPE, SIG_IGN);  // a dead ffmpeg is an error, not death
    std::string log;
    if (!o.checkpoint.empty()) {
      log = FramesLogPath(o.checkpoint);
      if (!o.resume) WriteFileAtomically(log, SequenceHeader(job));
    }
    writer.emplace(job.plan, job.animation->fps, log);
  }
  const std::string journal_held = root && o.resume ? JournalSettingsAt(o.checkpoint) : "";
  std::vector<FrameTiming> timings;
  FloatModeGuard float_mode;
  // What the frames' acceleration structures share is built once (for a moving mesh, its
  // BVH); the report counts it in the totals' build_seconds.
  const double t_shared = WallSeconds();
  const FrameAccels frame_accels(*job.base, *job.animation, job.settings.intersector,
                                 BuildThreads(cluster));
  const double shared_build = WallSeconds() - t_shared;
  const FrameProvider frame_at = [&](int i) {
    return BuildFrame(job, todo[i], sequence_hash, journal_held, frame_accels);
  };
  double first_render = 0, last_row = 0;  // the sequence's render span, on rank 0
  const FrameSink frame_done = [&](int i, const SequenceFrame& built, FrameResult&& frame) {
    WarnNonFiniteSamples(frame, job.settings, todo[i]);
    last_row = WallSeconds();
    if (timings.empty()) first_render = last_row - frame.render_seconds;
    FrameTiming timing;
    timing.frame = todo[i];
    timing.build = built.build_seconds;
    timing.render = frame.render_seconds;
    timing.startup = frame.startup_seconds;
    timing.rays = frame.rays;
    timing.resumed_rows = frame.resumed_rows;
    timing.wall = WallSeconds() - built.built_at;
    timings.push_back(timing);
    progress.Add(height, timing.rays);
    progress.SetTitle("frame " + std::to_string(std::min(todo.size(), i + size_t{2})) + "/" +
                      std::to_string(todo.size()));
    if (!o.profile.empty())
      WriteFileAtomically(FramePath(o.profile, todo[i]),
                          ProfileCsv(*built.bands, frame, built.run.wire));
    writer->Push(todo[i], std::move(frame.pixels));
    // A frame that could not be written ends the job now rather than after every frame.
    if (const std::string failure = writer->failure(); !failure.empty() && cluster.distributed())
      cluster.Abort(failure, 1);
  };
  progress.SetTitle("frame 1/" + std::to_string(todo.size()));
  RunOptions job_run = job.settings.run;
  job_run.scene_hash = base_hash;
  job_run.settings = SettingsLine(job.settings, job_run.scene_hash);
  job_run.progress = root && !o.quiet;
  const int code =
      CarriesFrames(job_run, cluster)
          ? RenderSequence(static_cast<int>(todo.size()), frame_at, frame_done, job_run, cluster)
          : RenderFrameByFrame(static_cast<int>(todo.size()), frame_at, frame_done, writer,
                               cluster);
  if (code) return code;
  if (!root) return 0;
  const std::string failure = writer->Finish();
  progress.Finish();
  if (!failure.empty()) throw RuntimeFailure(failure);
  const double t_end = WallSeconds();
  if (!o.report.empty())
    WriteFileAtomically(
        o.report,
        SequenceReportJson(o, job, timings, cluster.size(), t_end - job.t_start,
                           t_loaded - job.t_start, last_row - first_render, writer->busy_seconds(),
                           shared_build, FrameAccels::ModeName(frame_accels.mode())));
  if (!o.quiet) PrintSummary(o, job, timings.size(), t_end - t_loaded, last_row - first_render);
  cluster.EndIfFrozen(std::to_string(timings.size()) + " of " + std::to_string(todo.size()) +
                      " frames are");
  return 0;
}

std::vector<int> ParseFrames(const std::string& text, int frames) {
  int first = 1, last = frames;
  if (text != "all") {
    const size_t dash = text.find('-');
    if (dash == std::string::npos) {
      first = last = ParseFrameNumber(text, text);
    } else {
      first = ParseFrameNumber(text.substr(0, dash), text);
      last = ParseFrameNumber(text.substr(dash + 1), text);
    }
    if (first < 1 || last > frames || first > last)
      throw UsageError("--frames " + text + ": the scene's frames are 1 to " +
                       std::to_string(frames) + (first > last ? " and A-B needs A <= B" : ""));
  }
  std::vector<int> out;
  for (int f = first; f <= last; ++f) out.push_back(f);
  return out;
}

bool IsFramePattern(const std::string& path) {
  return FindConversion(path).begin != std::string::npos;
}

bool NamesFrames(const std::string& path) {
  try {
    return IsFramePattern(path);
  } catch (const UsageError&) {
    return false;
  }
}

std::string FramePath(const std::string& pattern, int frame) {
  const Conversion c = FindConversion(pattern);
  if (c.begin == std::string::npos) return pattern;
  char number[32];
  std::snprintf(number, sizeof number, c.zero ? "%0*d" : "%*d", c.width, frame);
  return Unescape(pattern.substr(0, c.begin)) + number + Unescape(pattern.substr(c.end));
}

bool IsVideoPath(const std::string& path) {
  const std::string ext = Lower(std::filesystem::path(path).extension().string());
  return ext == ".mp4" || ext == ".webm";
}

std::string FindFfmpeg() {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const std::string candidate = (dir.empty() ? std::string(".") : dir) + "/ffmpeg";
    if (::access(candidate.c_str(), X_OK) == 0) return candidate;
  }
  return "";
}

SequencePlan PlanSequence(const RenderOptions& o, const Animation& animation, bool default_output) {
  SequencePlan plan;
  plan.frames = ParseFrames(o.frames.empty() ? "all" : o.frames, animation.frames);
  plan.output = o.output;
  if (default_output && plan.frames.size() > 1) {
    const std::string ext = o.format.empty() ? "png" : o.format;
    const std::string name = DefaultOutputName(o.scene, ext);
    plan.output = name.substr(0, name.size() - ext.size() - 1) + "-%04d." + ext;
  }
  // A pattern takes any number of frames, one included: a render farm gives each task the
  // job's one pattern and a chunk of frames, often a single one.
  if (!o.profile.empty() && plan.frames.size() > 1 && !IsFramePattern(o.profile))
    throw UsageError("--profile " + o.profile +
                     ": many frames need a pattern such as prof-%04d.csv");
  if (plan.output.empty()) return plan;
  plan.video = IsVideoPath(plan.output);
  plan.pattern = !plan.video && IsFramePattern(plan.output);
  if (plan.video) {
    if (!o.checkpoint.empty())
      throw UsageError(
          "--checkpoint: a video cannot be resumed; write frames with -o NAME-%04d.png");
    if (o.wire != "auto" && o.wire != "rgb8")
      throw UsageError("--wire " + o.wire + ": a video is made from 8-bit rows; use auto or rgb8");
  } else if (plan.frames.size() > 1 && !plan.pattern) {
    throw UsageError("-o " + plan.output + ": " + std::to_string(plan.frames.size()) +
                     " frames need a file name pattern such as out/orbit-%04d.png, or a .mp4 or "
                     ".webm video");
  }
  return plan;
}

std::vector<int> FramesToRender(const RenderOptions& o, const SequenceJob& job) {
  const SequencePlan& plan = job.plan;
  std::set<int> done;
  if (o.resume) done = ReadFramesLog(FramesLogPath(o.checkpoint), SequenceHeader(job));
  std::vector<int> todo;
  for (int f : plan.frames)
    if (!done.count(f)) todo.push_back(f);
  if (!o.profile.empty() && !todo.empty()) CheckOutputPath(FramePath(o.profile, todo.front()));
  // Each frame's files against the job's single files (CheckOutputs compared those among
  // themselves) and against each other.
  if (plan.pattern || NamesFrames(o.profile)) {
    const std::vector<std::pair<std::string, std::string>> singles = SingleOutputFiles(o);
    for (int f : todo) {
      std::vector<std::pair<std::string, std::string>> files = singles;
      if (plan.pattern) files.push_back({"-o", FramePath(plan.output, f)});
      if (NamesFrames(o.profile)) files.push_back({"--profile", FramePath(o.profile, f)});
      CheckDistinctFiles(files, singles.size());
    }
  }
  if (plan.output.empty()) return todo;
  if (plan.video) {
    if (FindFfmpeg().empty())
      throw UsageError("-o " + plan.output +
                       ": encoding a video needs the ffmpeg program, which is not on PATH "
                       "(scripts/install-deps.sh video installs it)");
    CheckOutputPath(plan.output);  // its folder exists and is writable
    if (!o.overwrite && std::filesystem::exists(plan.output))
      throw UsageError(plan.output + " exists; --overwrite replaces it");
    return todo;
  }
  FormatFromPath(plan.output);
  if (!todo.empty()) CheckOutputPath(FramePath(plan.output, todo.front()));
  // Under --resume, a frame the log lacks is rendered again whatever file is there; one
  // frame to a plain file name replaces it, as a still scene's image does.
  if (plan.pattern && !o.overwrite && !o.resume)
    for (int f : todo)
      if (std::filesystem::exists(FramePath(plan.output, f)))
        throw UsageError(FramePath(plan.output, f) +
                         " exists; --overwrite replaces existing frames");
  return todo;
}

std::vector<std::pair<std::string, std::string>> SingleOutputFiles(const RenderOptions& o) {
  std::vector<std::pair<std::string, std::string>> files;
  std::error_code ec;
  if (std::filesystem::is_regular_file(o.scene, ec)) files.push_back({"the scene", o.scene});
  if (!o.output.empty() && !NamesFrames(o.output)) files.push_back({"-o", o.output});
  if (!o.traced_map.empty()) files.push_back({"--traced-map", o.traced_map});
  if (!o.report.empty()) files.push_back({"--report", o.report});
  if (!o.profile.empty() && !NamesFrames(o.profile)) files.push_back({"--profile", o.profile});
  if (!o.checkpoint.empty()) files.push_back({"--checkpoint", o.checkpoint});
  return files;
}

void CheckOutputsSpareInputs(const std::vector<std::pair<std::string, std::string>>& outputs,
                             const SceneFiles& inputs) {
  for (const auto& [option, path] : outputs) {
    if (option == "the scene") continue;  // CheckDistinctFiles compared it
    for (const auto& read : inputs.files())
      if (SameFile(read.first, path))
        throw UsageError(option + " " + path + ": a file the scene reads" +
                         (read.first == path ? std::string() : " (" + read.first + ")") +
                         "; writing it would destroy the scene");
  }
}

void CheckDistinctFiles(const std::vector<std::pair<std::string, std::string>>& files,
                        size_t known_distinct) {
  for (size_t j = std::max<size_t>(1, known_distinct); j < files.size(); ++j)
    for (size_t i = 0; i < j; ++i)
      if (SameFile(files[i].second, files[j].second))
        throw UsageError(
            files[j].first + " " + files[j].second + ": the same file as " + files[i].first +
            (files[i].second == files[j].second ? std::string() : " " + files[i].second));
}

}  // namespace rowtrace
