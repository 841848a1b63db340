// The frame across MPI ranks. On every rank the main thread does all the talking (MPI is
// initialised FUNNELED) while a TBB arena renders bands from a local queue; rank 0 also
// gathers rows into the image, journals them and draws the progress.
#include <mpi.h>
#include <sched.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <list>
#include <mutex>
#include <thread>

#include "accel/parallel.h"
#include "cluster/cluster.h"
#include "cluster/frame_internal.h"
#include "cluster/schedule.h"
#include "cluster/wire.h"
#include "core/error.h"
#include "core/fnv1a.h"
#include "core/progress.h"
#include "render/renderer.h"

namespace rowtrace {
namespace {

constexpr double kHeartbeatSeconds = 0.5;
// An idle main loop waits for a finished band at most this long before it looks for MPI
// messages again (cluster/schedule.h). Beside render threads, looking often costs them:
// on 2 cores, a 200 us loop gave dynamic -np 2 1.83x over one process, 1 ms 1.94x
// (whitted 1800x1200), so only a loop that expects an answer looks often.
std::chrono::microseconds Poll(int us) { return std::chrono::microseconds(us); }

// Seconds without a word from a rank before the root gives up on it.
double RankTimeout() {
  const char* v = std::getenv("ROWTRACE_RANK_TIMEOUT");
  const double s = v ? std::atof(v) : 0;
  return s > 0 ? s : 10.0;
}


// Bands this rank may start, fed by the main thread and drained by the render threads.
class BandQueue {
 public:
  void Add(int band) {
    { std::lock_guard<std::mutex> l(m_); bands_.push_back(band); }
    cv_.notify_one();
  }
  void Close() {
    { std::lock_guard<std::mutex> l(m_); closed_ = true; }
    cv_.notify_all();
  }
  void Stop() {
    { std::lock_guard<std::mutex> l(m_); stopped_ = true; }
    cv_.notify_all();
  }
  size_t Unstarted() {
    std::lock_guard<std::mutex> l(m_);
    return bands_.size();
  }
  bool closed() {
    std::lock_guard<std::mutex> l(m_);
    return closed_;
  }
  // Blocks until there is a band, or none will come.
  bool Pop(int* band) {
    std::unique_lock<std::mutex> l(m_);
    cv_.wait(l, [&] { return stopped_ || closed_ || !bands_.empty(); });
    if (stopped_ || bands_.empty()) return false;
    *band = bands_.front();
    bands_.pop_front();
    return true;
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<int> bands_;
  bool closed_ = false;
  bool stopped_ = false;
};

// A band finished by a render thread, handed to the main thread.
struct FinishedBand {
  int band = 0;
  uint64_t rays = 0;
  double seconds = 0;
  std::string message;  // the band encoded for the root (workers only)
};

// Where render lanes put a finished band: a worker encodes it for the wire, the root
// keeps it in its frame.
struct LaneOutput {
  bool encode = false;  // worker
  Wire wire = Wire::kFloat;
  uint8_t keep = 0;             // root: BandForm bits
  FramePixels* frame = nullptr;  // root
  std::vector<PixelOrigin>* origins = nullptr;  // root, when the map is gathered
};

// Runs `threads` render lanes over the queue in a TBB arena, off the main thread.
class RenderLanes {
 public:
  RenderLanes(const BandRenderer& bands, BandQueue& queue, int threads, LaneOutput output, bool need_origins)
      : bands_(bands), queue_(queue), threads_(threads), output_(output), need_origins_(need_origins),
        stats_(threads), busy_(threads, 0.0) {}
  ~RenderLanes() { Join(); }

  void Start() {
    // A rank bound to fewer cores than it has threads still gets them all (TBB would cap
    // its workers at the affinity mask); the root warns about the binding instead.
    limit_ = std::make_unique<ThreadLimit>(threads_);
    driver_ = std::thread([this] {
      RunLanes(threads_, [this](int lane) { Lane(lane); });
      done_ = true;
      { std::lock_guard<std::mutex> l(m_); }  // a waiter between its check and its wait still wakes
      finished_cv_.notify_all();
    });
  }
  void Join() {
    if (driver_.joinable()) driver_.join();
  }
  bool done() const { return done_; }
  // Returns once a band has finished (or the lanes have), or after `timeout`.
  void WaitForBand(std::chrono::microseconds timeout) {
    std::unique_lock<std::mutex> l(m_);
    finished_cv_.wait_for(l, timeout, [&] { return !finished_.empty() || !failure_.empty() || done_; });
  }
  std::deque<FinishedBand> Take() {
    std::lock_guard<std::mutex> l(m_);
    std::deque<FinishedBand> out;
    out.swap(finished_);
    return out;
  }
  bool failed(std::string* message, int* code) {
    std::lock_guard<std::mutex> l(m_);
    if (failure_.empty()) return false;
    *message = failure_;
    *code = failure_code_;
    return true;
  }
  BandStats stats() const {
    BandStats s;
    for (const BandStats& l : stats_) s += l;
    return s;
  }
  double busy_per_thread() const {
    double b = 0;
    for (double l : busy_) b += l;
    return b / threads_;
  }

 private:
  void Lane(int lane) {
    FloatModeGuard float_mode;  // this thread may be new to the renderer's float mode
    const int width = bands_.width();
    std::vector<RGB> pixels;
    std::vector<PixelOrigin> origins;
    std::vector<uint8_t> scratch;
    int band;
    try {
      while (queue_.Pop(&band)) {
        const double t0 = WallSeconds();
        const int y0 = bands_.FirstRow(band);
        const int rows = bands_.RowsIn(band);
        const uint64_t rays_before = stats_[lane].rays.Total();
        RGB* px;
        if (!output_.encode && (output_.keep & kBandLinear)) {
          px = output_.frame->LinearRow(y0);
        } else {
          pixels.resize(static_cast<size_t>(rows) * width);
          px = pixels.data();
        }
        PixelOrigin* org = nullptr;
        if (need_origins_) {
          if (output_.encode) {
            origins.resize(static_cast<size_t>(rows) * width);
            org = origins.data();
          } else {
            org = output_.origins->data() + static_cast<size_t>(y0) * width;
          }
        }
        bands_.RenderBand(band, px, org, &stats_[lane]);
        FinishedBand f;
        f.band = band;
        f.rays = stats_[lane].rays.Total() - rays_before;
        if (output_.encode)
          AppendBand(&f.message, output_.wire, BandFacts{band, f.rays, WallSeconds() - t0, 0}, px, org, width, rows);
        else
          StoreBand(band, output_.keep, px, output_.frame, &scratch);
        f.seconds = WallSeconds() - t0;
        busy_[lane] += f.seconds;
        {
          std::lock_guard<std::mutex> l(m_);
          finished_.push_back(std::move(f));
        }
        finished_cv_.notify_one();
      }
    } catch (const Error& e) {
      Fail(e.what(), e.exit_code());
    } catch (const std::exception& e) {
      Fail(e.what(), 1);
    }
  }
  void Fail(const std::string& message, int code) {
    {
      std::lock_guard<std::mutex> l(m_);
      if (failure_.empty()) {
        failure_ = message;
        failure_code_ = code;
      }
    }
    queue_.Stop();
    finished_cv_.notify_all();
  }

  const BandRenderer& bands_;
  BandQueue& queue_;
  const int threads_;
  const LaneOutput output_;
  const bool need_origins_;
  std::vector<BandStats> stats_;
  std::vector<double> busy_;
  std::unique_ptr<ThreadLimit> limit_;
  std::thread driver_;
  std::atomic<bool> done_{false};
  std::mutex m_;
  std::condition_variable finished_cv_;
  std::deque<FinishedBand> finished_;
  std::string failure_;
  int failure_code_ = 1;
};

// Non-blocking sends whose buffers live until MPI is done with them.
class Outgoing {
 public:
  void Send(std::string bytes, int dest, int tag) {
    pending_.emplace_back();
    Pending& p = pending_.back();
    p.bytes = std::move(bytes);
    MPI_Isend(p.bytes.data(), static_cast<int>(p.bytes.size()), MPI_BYTE, dest, tag, MPI_COMM_WORLD, &p.request);
    Count(p.bytes.size());
  }
  void Count(size_t bytes) {
    ++messages;
    bytes_sent += bytes;
    last_send = WallSeconds();
  }
  void Poll() {
    for (auto it = pending_.begin(); it != pending_.end();) {
      int flag = 0;
      MPI_Test(&it->request, &flag, MPI_STATUS_IGNORE);
      it = flag ? pending_.erase(it) : std::next(it);
    }
  }
  bool empty() const { return pending_.empty(); }

  uint64_t messages = 0;
  uint64_t bytes_sent = 0;
  double last_send = 0;

 private:
  struct Pending {
    std::string bytes;
    MPI_Request request;
  };
  std::list<Pending> pending_;
};

struct RankInfo {
  int32_t threads = 1;
  int32_t cores_bound = 0;
  uint64_t scene_hash = 0;
  uint64_t settings_hash = 0;
};

bool Receive(int source, int tag, MPI_Status* status, std::string* bytes) {
  int flag = 0;
  MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, status);
  if (!flag) return false;
  int n = 0;
  MPI_Get_count(status, MPI_BYTE, &n);
  bytes->resize(static_cast<size_t>(n));
  MPI_Recv(bytes->data(), n, MPI_BYTE, status->MPI_SOURCE, status->MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return true;
}

std::string FailureText(int code, const std::string& message) {
  return std::to_string(code) + " " + message;
}

void ParseFailure(const std::string& text, int* code, std::string* message) {
  const size_t sp = text.find(' ');
  *code = std::atoi(text.substr(0, sp).c_str());
  if (*code == 0) *code = 1;
  *message = sp == std::string::npos ? text : text.substr(sp + 1);
}

void RunWorker(const BandRenderer& bands, const RunOptions& options, Cluster& cluster, int threads,
               const std::vector<int>& todo, FrameResult* result) {
  const bool need_origins = options.TracksOrigins();
  BandQueue queue;
  Outgoing out;
  const int rank = cluster.rank(), ranks = cluster.size();
  std::string failure;
  int failure_code = 0;

  if (options.schedule == Schedule::kPaper) {
    // The paper's job block, by a blocking MPI_Send from the root.
    MPI_Status status;
    MPI_Probe(0, kTagJob, MPI_COMM_WORLD, &status);
    int n = 0;
    MPI_Get_count(&status, MPI_BYTE, &n);
    std::string bytes(static_cast<size_t>(n), '\0');
    MPI_Recv(bytes.data(), n, MPI_BYTE, 0, kTagJob, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    const JobBlock job = DecodeJobBlock(bytes);
    if (job.settings != options.settings || job.scene_hash != options.scene_hash || job.width != bands.width() ||
        job.height != bands.height() || job.begin < 0 || job.end > static_cast<int>(todo.size())) {
      failure = "job block does not match this rank's scene and settings (" + job.settings + ")";
      failure_code = 1;
    } else {
      for (int i = job.begin; i < job.end; ++i) queue.Add(todo[i]);
    }
    queue.Close();
  } else if (options.schedule == Schedule::kInterleaved) {
    for (int i = 0; i < static_cast<int>(todo.size()); ++i)
      if (InterleavedOwns(i, rank, ranks)) queue.Add(todo[i]);
    queue.Close();
  }

  LaneOutput output;
  output.encode = true;
  output.wire = options.wire;
  RenderLanes lanes(bands, queue, threads, output, need_origins);
  lanes.Start();
  // Under dynamic, rank 0 sends the first chunk unasked.
  bool asked = options.schedule == Schedule::kDynamic, no_more = options.schedule != Schedule::kDynamic;
  int64_t rows_sent = 0;
  out.last_send = WallSeconds();
  std::string bytes;
  // Every band finished since the last pass goes in one message.
  auto send_bands = [&](std::string message) {
    if (options.schedule == Schedule::kPaper) {
      MPI_Send(message.data(), static_cast<int>(message.size()), MPI_BYTE, 0, kTagBands, MPI_COMM_WORLD);
      out.Count(message.size());
    } else {
      out.Send(std::move(message), 0, kTagBands);
    }
  };
  for (;;) {
    bool active = false;
    const bool lanes_done = lanes.done();  // read first: every band finished before it is taken below
    std::string message;
    for (FinishedBand& f : lanes.Take()) {
      active = true;
      rows_sent += bands.RowsIn(f.band);
      message += f.message;
    }
    if (!message.empty()) send_bands(std::move(message));
    out.Poll();
    if (failure.empty()) lanes.failed(&failure, &failure_code);
    if (!failure.empty()) {
      // The root prints the line and ends the job; if it cannot, this rank does.
      const std::string text = FailureText(failure_code, failure);
      MPI_Send(text.data(), static_cast<int>(text.size()), MPI_BYTE, 0, kTagFailed, MPI_COMM_WORLD);
      std::this_thread::sleep_for(std::chrono::seconds(10));
      cluster.Abort(cluster.RankName(rank) + ": " + failure, failure_code);
    }
    if (!no_more && !asked && queue.Unstarted() <= static_cast<size_t>(RequestAheadThreshold(threads))) {
      out.Send(std::string(), 0, kTagRequest);
      asked = true;
    }
    MPI_Status status;
    while (Receive(0, kTagChunk, &status, &bytes)) {
      active = true;
      int begin, end;
      DecodeSpan(bytes, &begin, &end);
      asked = false;
      if (begin == end) {
        no_more = true;
        queue.Close();
      }
      for (int i = begin; i < end && i < static_cast<int>(todo.size()); ++i) queue.Add(todo[i]);
    }
    if (lanes_done && out.empty()) break;
    if (WallSeconds() - out.last_send > kHeartbeatSeconds) out.Send(std::string(), 0, kTagHeartbeat);
    if (!active) lanes.WaitForBand(Poll(asked ? kWorkerWaitingPollUs : kWorkerIdlePollUs));
  }
  lanes.Join();
  RankReport report;
  report.rows = rows_sent;
  report.stats = lanes.stats();
  report.busy_seconds = lanes.busy_per_thread();
  report.messages = out.messages + 1;
  const std::string done = EncodeReport(report);
  report.bytes_sent = out.bytes_sent + done.size();
  const std::string final_report = EncodeReport(report);
  MPI_Send(final_report.data(), static_cast<int>(final_report.size()), MPI_BYTE, 0, kTagDone, MPI_COMM_WORLD);
  MPI_Barrier(MPI_COMM_WORLD);
  result->is_root = false;
}

void RunRoot(const BandRenderer& bands, const RunOptions& options, Cluster& cluster,
             const std::vector<RankInfo>& info, const std::vector<int>& todo, Journal* journal, double t0,
             FrameResult* result) {
  const int ranks = cluster.size(), width = bands.width();
  const bool need_origins = options.TracksOrigins();
  const bool root_renders = ranks == 1 || options.schedule != Schedule::kPaper;
  const int threads = info[0].threads;
  BandQueue queue;
  Outgoing out;
  int next = 0;  // first position not yet handed out (dynamic)
  const int count = static_cast<int>(todo.size());
  int total_threads = 0;
  for (int r = 0; r < ranks; ++r)
    if (r > 0 || root_renders) total_threads += info[r].threads;

  if (options.schedule == Schedule::kPaper && ranks > 1) {
    for (int w = 1; w < ranks; ++w) {
      const Span s = PaperBlock(w - 1, ranks - 1, count);
      JobBlock job;
      job.begin = s.begin;
      job.end = s.end;
      job.first_row = s.empty() ? 0 : bands.FirstRow(todo[s.begin]);
      job.last_row = s.empty() ? -1 : bands.FirstRow(todo[s.end - 1]) + bands.RowsIn(todo[s.end - 1]) - 1;
      job.width = width;
      job.height = bands.height();
      job.scene_hash = options.scene_hash;
      job.settings = options.settings;
      const std::string bytes = EncodeJobBlock(job);
      MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, w, kTagJob, MPI_COMM_WORLD);
      out.Count(bytes.size());
    }
    queue.Close();
  } else if (options.schedule == Schedule::kPaper || options.schedule == Schedule::kInterleaved) {
    for (int i = 0; i < count; ++i)
      if (InterleavedOwns(i, 0, ranks)) queue.Add(todo[i]);
    queue.Close();
  } else {
    // Every worker's first chunk, unasked: an empty one tells it there is no work.
    for (int w = 1; w < ranks; ++w) {
      const int n = DynamicChunk(count - next, info[w].threads, total_threads);
      out.Send(EncodeSpan(next, next + n), w, kTagChunk);
      next += n;
    }
  }

  int64_t rows_expected = 0;
  for (int band : todo) rows_expected += bands.RowsIn(band);
  int64_t rows_got = 0;
  std::vector<bool> done(ranks, false);
  done[0] = true;
  int workers_left = ranks - 1;
  std::vector<double> last_heard(ranks, WallSeconds());
  std::vector<double> finish(ranks, 0);
  std::vector<RankReport> reports(ranks);
  const double timeout = RankTimeout();
  double root_finish = 0, last_row_at = MPI_Wtime();

  Progress progress("render", bands.height(), options.progress);
  progress.Add(result->resumed_rows, 0);
  LaneOutput output;
  output.keep = KeptForm(options);
  output.frame = &result->pixels;
  output.origins = &result->origins;
  RenderLanes lanes(bands, queue, threads, output, need_origins);
  if (root_renders) lanes.Start();
  bool root_lanes_done = !root_renders;

  auto journal_rows = [&](int y0, int rows) {
    if (!journal) return;
    for (int k = 0; k < rows; ++k)
      journal->Append(y0 + k, result->pixels.LinearRow(y0 + k),
                      result->origins.data() + static_cast<size_t>(y0 + k) * width);
  };
  std::string bytes;
  std::string message;
  int code = 0;
  for (;;) {
    bool active = false;
    const bool lanes_done = lanes.done();  // read first: every band finished before it is taken below
    for (const FinishedBand& f : lanes.Take()) {
      active = true;
      const int y0 = bands.FirstRow(f.band), rows = bands.RowsIn(f.band);
      journal_rows(y0, rows);
      progress.Add(rows, f.rays);
      rows_got += rows;
      reports[0].rows += rows;
      last_row_at = MPI_Wtime();
      if (options.profile_bands) result->band_seconds[f.band] = f.seconds;
    }
    if (lanes.failed(&message, &code)) cluster.Abort(cluster.RankName(0) + ": " + message, code);
    if (root_renders && options.schedule == Schedule::kDynamic && !queue.closed() &&
        queue.Unstarted() <= static_cast<size_t>(RequestAheadThreshold(threads))) {
      const int n = DynamicChunk(count - next, threads, total_threads);
      for (int i = next; i < next + n; ++i) queue.Add(todo[i]);
      next += n;
      if (n == 0) queue.Close();
    }
    MPI_Status status;
    for (int drained = 0; drained < 256 && Receive(MPI_ANY_SOURCE, MPI_ANY_TAG, &status, &bytes); ++drained) {
      active = true;
      const int src = status.MPI_SOURCE;
      last_heard[src] = WallSeconds();
      switch (status.MPI_TAG) {
        case kTagBands: {
          std::vector<BandFacts> got;
          try {
            got = AcceptBands(bytes, &result->pixels, need_origins ? result->origins.data() : nullptr);
          } catch (const RuntimeFailure& e) {
            cluster.Abort(cluster.RankName(src) + " sent a bad message: " +
                              e.what(),
                          1);
          }
          for (const BandFacts& f : got) {
            const int y0 = bands.FirstRow(f.band), rows = bands.RowsIn(f.band);
            journal_rows(y0, rows);
            progress.Add(rows, f.rays);
            rows_got += rows;
            if (options.profile_bands) {
              result->band_seconds[f.band] = f.seconds;
              result->band_bytes[f.band] = f.bytes;
            }
          }
          last_row_at = MPI_Wtime();
          break;
        }
        case kTagRequest: {
          const int n = DynamicChunk(count - next, info[src].threads, total_threads);
          out.Send(EncodeSpan(next, next + n), src, kTagChunk);
          next += n;
          break;
        }
        case kTagDone:
          reports[src] = DecodeReport(bytes);
          finish[src] = MPI_Wtime() - t0;
          if (!done[src]) --workers_left;
          done[src] = true;
          break;
        case kTagFailed:
          ParseFailure(bytes, &code, &message);
          cluster.Abort(cluster.RankName(src) + ": " + message, code);
        case kTagHeartbeat: break;
        default:
          cluster.Abort(cluster.RankName(src) + " sent a message with tag " +
                            std::to_string(status.MPI_TAG),
                        1);
      }
    }
    out.Poll();
    if (!root_lanes_done && lanes_done) {
      root_lanes_done = true;
      root_finish = MPI_Wtime() - t0;
    }
    const double now = WallSeconds();
    for (int r = 1; r < ranks; ++r)
      if (!done[r] && now - last_heard[r] > timeout) {
        char line[128];
        std::snprintf(line, sizeof line, " stopped answering: nothing heard from it for %.0f s", now - last_heard[r]);
        cluster.Abort(cluster.RankName(r) + line, 1);
      }
    if (rows_got >= rows_expected && workers_left == 0 && root_lanes_done && out.empty()) break;
    if (!active) lanes.WaitForBand(Poll(root_renders ? RootPollUs(ranks - 1) : kGatherOnlyPollUs));
  }
  lanes.Join();
  result->render_seconds = last_row_at - t0;
  if (journal) journal->Sync();
  MPI_Barrier(MPI_COMM_WORLD);
  progress.Finish();

  reports[0].stats = lanes.stats();
  reports[0].busy_seconds = root_renders ? lanes.busy_per_thread() : 0;
  reports[0].messages = out.messages;
  reports[0].bytes_sent = out.bytes_sent;
  finish[0] = root_renders ? root_finish : result->render_seconds;
  for (int r = 0; r < ranks; ++r) {
    RankStats s;
    s.rank = r;
    s.host = cluster.HostOf(r);
    s.threads = info[r].threads;
    s.rows = reports[r].rows;
    s.traced_pixels = reports[r].stats.traced_pixels;
    s.busy_seconds = reports[r].busy_seconds;
    s.finish_seconds = finish[r];
    s.idle_seconds = std::max(0.0, result->render_seconds - s.busy_seconds);
    result->per_rank.push_back(s);
    result->stats += reports[r].stats;
    result->messages += reports[r].messages;
    result->bytes_sent += reports[r].bytes_sent;
  }
  if (options.progress) {
    // The paper's lines: when each worker finished, by the root's clock.
    for (const RankStats& s : result->per_rank) {
      if (s.rank == 0 && !root_renders) continue;
      std::fprintf(stderr, "rank %d (%s, %d thread%s): %lld rows, finished at %.3f s, busy %.3f s, idle %.3f s\n",
                   s.rank, s.host.c_str(), s.threads, s.threads == 1 ? "" : "s", static_cast<long long>(s.rows),
                   s.finish_seconds, s.busy_seconds, s.idle_seconds);
    }
  }
}

FrameResult RenderFrameMpi(const BandRenderer& bands, const RunOptions& options, Cluster& cluster) {
  const double t_setup = WallSeconds();
  const int ranks = cluster.size();
  FrameResult result;
  result.ranks = ranks;
  result.schedule = options.schedule;

  RankInfo mine;
  // By default the CPUs this rank may run on, shared with the ranks bound to the same ones.
  mine.cores_bound = AllowedCpus();
  const int cpus = mine.cores_bound > 0 ? mine.cores_bound : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  mine.threads = options.threads > 0 ? options.threads : std::max(1, cpus / std::max(1, cluster.ranks_sharing_cpus()));
  mine.scene_hash = options.scene_hash;
  mine.settings_hash = Fnv1a(options.settings);
  std::vector<RankInfo> info(cluster.is_root() ? ranks : 0);
  MPI_Gather(&mine, sizeof mine, MPI_BYTE, info.data(), sizeof mine, MPI_BYTE, 0, MPI_COMM_WORLD);

  // The root checks every rank loaded the same scene with the same settings, and opens
  // the journal; any problem stops all ranks before the render.
  std::vector<int> todo;
  std::unique_ptr<Journal> journal;
  int code = 0;
  std::string message;
  const bool need_origins = options.TracksOrigins();
  if (cluster.is_root()) {
    result.pixels = FramePixels(bands.width(), bands.height(), bands.BandHeight());
    result.pixels.Allocate(KeptForm(options) | DeliveredForm(options.wire));
    if (need_origins) result.origins.resize(static_cast<size_t>(bands.width()) * bands.height());
    if (options.profile_bands) {
      result.band_seconds.resize(bands.BandCount());
      result.band_bytes.resize(bands.BandCount());
    }
    for (int r = 1; r < ranks && code == 0; ++r) {
      if (info[r].scene_hash != mine.scene_hash) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "loaded a different scene (hash %016llx; rank 0 has %016llx)",
                      static_cast<unsigned long long>(info[r].scene_hash),
                      static_cast<unsigned long long>(mine.scene_hash));
        message = cluster.RankName(r) + " " + buf;
        code = 1;
      } else if (info[r].settings_hash != mine.settings_hash) {
        message = cluster.RankName(r) +
                  " was started with other render settings than rank 0";
        code = 1;
      }
    }
    if (code == 0) {
      try {
        journal = OpenCheckpoint(bands, options, &result.pixels, &result.origins, &todo, &result.resumed_rows);
      } catch (const Error& e) {
        code = e.exit_code();
        message = e.what();
      }
    }
    for (int r = 0; r < ranks; ++r)
      if (info[r].cores_bound > 0 && info[r].cores_bound < info[r].threads && options.progress)
        std::fprintf(stderr,
                     "warning: %s runs %d threads bound to %d core%s; start mpirun with --bind-to none\n",
                     cluster.RankName(r).c_str(), info[r].threads, info[r].cores_bound,
                     info[r].cores_bound == 1 ? "" : "s");
  }
  // Only the root has checked anything here; the others agree to its verdict.
  if (const int failed = cluster.Agree(code, message)) {
    result.is_root = false;  // no rank writes anything
    result.exit_code = failed;
    return result;
  }
  int todo_count = static_cast<int>(todo.size());
  MPI_Bcast(&todo_count, 1, MPI_INT, 0, MPI_COMM_WORLD);
  todo.resize(static_cast<size_t>(todo_count));
  if (todo_count > 0) MPI_Bcast(todo.data(), todo_count, MPI_INT, 0, MPI_COMM_WORLD);

  // The paper synchronises before distributing the work, and times from there.
  MPI_Barrier(MPI_COMM_WORLD);
  result.startup_seconds = cluster.startup_seconds() + (WallSeconds() - t_setup);
  const double t0 = MPI_Wtime();
  // Past this point a rank cannot leave alone without leaving the others waiting on it.
  try {
    if (cluster.is_root()) {
      RunRoot(bands, options, cluster, info, todo, journal.get(), t0, &result);
      if (!options.keep_origins) result.origins = {};
    } else {
      RunWorker(bands, options, cluster, mine.threads, todo, &result);
    }
  } catch (const Error& e) {
    cluster.Abort(cluster.RankName(cluster.rank()) + ": " + e.what(), e.exit_code());
  } catch (const std::exception& e) {
    cluster.Abort(cluster.RankName(cluster.rank()) + ": " + e.what(), 1);
  }
  return result;
}

}  // namespace

FrameResult RenderFrame(const BandRenderer& bands, const RunOptions& options, Cluster& cluster) {
  if (!cluster.distributed()) {
    FrameResult result = RenderFrameLocal(bands, options, options.threads);
    result.schedule = options.schedule;
    return result;
  }
  return RenderFrameMpi(bands, options, cluster);
}

}  // namespace rowtrace
