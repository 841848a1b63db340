// The root rank: hands out work, renders its own share unless the paper's schedule
// keeps it to gathering, takes every band into the frame, journals rows, draws the
// progress and gives up on a rank that falls silent. One handler per message tag.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <thread>

#include "cluster/frame_internal.h"
#include "cluster/mpi_roles.h"
#include "cluster/render_lanes.h"
#include "cluster/schedule.h"
#include "cluster/wire.h"
#include "core/error.h"
#include "core/progress.h"

namespace rowtrace {
namespace {

class Root {
 public:
  Root(const Interpolator& bands, const RunOptions& options, Cluster& cluster,
       const std::vector<RankInfo>& info, const std::vector<int>& todo, Journal* journal, double t0,
       FrameResult* result)
      : bands_(bands),
        options_(options),
        cluster_(cluster),
        info_(info),
        todo_(todo),
        journal_(journal),
        t0_(t0),
        result_(result),
        ranks_(cluster.size()),
        count_(static_cast<int>(todo.size())),
        root_renders_(ranks_ == 1 || options.schedule != Schedule::kPaper),
        progress_("render", bands.height(), options.progress),
        lanes_(
            bands, queue_, info[0].threads,
            LaneOutput{false, options.wire, KeptForm(options), &result->pixels, &result->origins},
            options.TracksOrigins()),
        incoming_(ranks_),
        watch_(cluster, incoming_),
        finish_(ranks_, 0),
        reports_(ranks_) {
    for (int r = 0; r < ranks_; ++r)
      if (r > 0 || root_renders_) total_threads_ += info[r].threads;
    for (int band : todo) rows_expected_ += bands.RowsIn(band);
  }

  void Run() {
    HandOutFirstWork();
    progress_.Add(result_->resumed_rows, 0);
    last_row_at_ = MPI_Wtime();
    if (root_renders_) lanes_.Start();
    bool root_lanes_done = !root_renders_;
    for (;;) {
      const bool lanes_done =
          lanes_.done();  // read first: every band finished before it is taken below
      bool active = TakeOwnBands();
      FeedOwnQueue();
      active |= ReceiveMessages();
      out_.Poll();
      if (!root_lanes_done && lanes_done) {
        root_lanes_done = true;
        root_finish_ = MPI_Wtime() - t0_;
      }
      watch_.Check();
      if (rows_got_ >= rows_expected_ && watch_.AllFinished() && root_lanes_done && out_.empty())
        break;
      if (!active)
        lanes_.WaitForBand(Poll(root_renders_ ? RootPollUs(ranks_ - 1) : kGatherOnlyPollUs));
    }
    lanes_.Join();
    result_->render_seconds = last_row_at_ - t0_;
    if (journal_) journal_->Sync();
    watch_.SendFinish();
    while (!watch_.AllGone()) {
      if (!ReceiveMessages()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      watch_.Check();
    }
    NoteFrozenRanks(cluster_, watch_.frozen());
    watch_.SendRelease();
    progress_.Finish();
    Report();
  }

 private:
  // The paper's job blocks, the interleaved share, or every worker's first dynamic
  // chunk, unasked (an empty one tells a worker there is no work).
  void HandOutFirstWork() {
    if (options_.schedule == Schedule::kPaper && ranks_ > 1) {
      for (int w = 1; w < ranks_; ++w) SendJobBlock(w, PaperBlock(w - 1, ranks_ - 1, count_));
      queue_.Close();
    } else if (options_.schedule == Schedule::kPaper ||
               options_.schedule == Schedule::kInterleaved) {
      for (int i = 0; i < count_; ++i) {
        const int owner = i % ranks_;  // the rank InterleavedOwns gives it
        if (owner == 0)
          queue_.Add(todo_[i]);
        else
          watch_.Handed(owner, bands_.RowsIn(todo_[i]));
      }
      queue_.Close();
    } else {
      for (int w = 1; w < ranks_; ++w) SendChunk(w);
    }
  }

  void SendJobBlock(int worker, const Span& s) {
    for (int i = s.begin; i < s.end; ++i) watch_.Handed(worker, bands_.RowsIn(todo_[i]));
    JobBlock job;
    job.begin = s.begin;
    job.end = s.end;
    job.first_row = s.empty() ? 0 : bands_.FirstRow(todo_[s.begin]);
    job.last_row =
        s.empty() ? -1 : bands_.FirstRow(todo_[s.end - 1]) + bands_.RowsIn(todo_[s.end - 1]) - 1;
    job.width = bands_.width();
    job.height = bands_.height();
    job.scene_hash = options_.scene_hash;
    job.settings = options_.settings;
    const std::string bytes = EncodeJobBlock(job);
    MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_BYTE, worker, kTagJob,
             MPI_COMM_WORLD);
    out_.Count(bytes.size());
  }

  void SendChunk(int worker) {
    const int n = DynamicChunk(count_ - next_, info_[worker].threads, total_threads_);
    for (int i = next_; i < next_ + n; ++i) watch_.Handed(worker, bands_.RowsIn(todo_[i]));
    out_.Send(EncodeSpan(next_, next_ + n), worker, kTagChunk);
    next_ += n;
  }

  // Rows that have reached the frame, from this rank's lanes or a worker.
  void RowsArrived(int band, uint64_t rays) {
    const int y0 = bands_.FirstRow(band), rows = bands_.RowsIn(band);
    if (journal_)
      for (int k = 0; k < rows; ++k)
        journal_->Append(y0 + k, result_->pixels.LinearRow(y0 + k),
                         result_->origins.data() + static_cast<size_t>(y0 + k) * bands_.width());
    progress_.Add(rows, rays);
    rows_got_ += rows;
    last_row_at_ = MPI_Wtime();
  }

  bool TakeOwnBands() {
    bool any = false;
    for (const FinishedBand& f : lanes_.Take()) {
      any = true;
      RowsArrived(f.band, f.rays);
      reports_[0].rows += bands_.RowsIn(f.band);
      if (options_.profile_bands) result_->band_seconds[f.band] = f.seconds;
    }
    std::string message;
    int code = 0;
    if (lanes_.failed(&message, &code)) cluster_.Abort(cluster_.RankName(0) + ": " + message, code);
    return any;
  }

  // Under dynamic the root takes chunks for its own lanes as a worker would ask for them.
  void FeedOwnQueue() {
    if (!root_renders_ || options_.schedule != Schedule::kDynamic || queue_.closed() ||
        queue_.Unstarted() > static_cast<size_t>(RequestAheadThreshold(info_[0].threads)))
      return;
    const int n = DynamicChunk(count_ - next_, info_[0].threads, total_threads_);
    for (int i = next_; i < next_ + n; ++i) queue_.Add(todo_[i]);
    next_ += n;
    if (n == 0) queue_.Close();
  }

  bool ReceiveMessages() {
    incoming_.Poll();
    int drained = 0, src = 0, tag = 0;
    for (; drained < 256 && incoming_.Take(&src, &tag, &bytes_); ++drained) {
      switch (tag) {
        case kTagBands:
          OnBands(src);
          break;
        case kTagRequest:
          SendChunk(src);
          break;
        case kTagDone:
          OnDone(src);
          break;
        case kTagFailed:
          AbortWithWorkerFailure(cluster_, src, bytes_);
          break;
        case kTagHeartbeat:
          break;
        case kTagGoodbye:
          watch_.SaidGoodbye(src);
          break;
        default:
          cluster_.Abort(cluster_.RankName(src) + " sent a message with tag " + std::to_string(tag),
                         1);
      }
    }
    return drained > 0;
  }

  void OnBands(int src) {
    std::vector<BandFacts> got;
    try {
      got = AcceptBands(bytes_, &result_->pixels,
                        options_.TracksOrigins() ? result_->origins.data() : nullptr);
    } catch (const RuntimeFailure& e) {
      cluster_.Abort(cluster_.RankName(src) + " sent a bad message: " + e.what(), 1);
    }
    for (const BandFacts& f : got) {
      watch_.Received(src, bands_.RowsIn(f.band));
      RowsArrived(f.band, f.rays);
      if (options_.profile_bands) {
        result_->band_seconds[f.band] = f.seconds;
        result_->band_bytes[f.band] = f.bytes;
      }
    }
  }

  void OnDone(int src) {
    reports_[src] = DecodeReport(bytes_);
    finish_[src] = MPI_Wtime() - t0_;
    watch_.Reported(src);
  }

  // Every rank's share into the result, and the paper's lines: when each rank finished,
  // by the root's clock.
  void Report() {
    reports_[0].stats = lanes_.stats();
    reports_[0].busy_seconds = root_renders_ ? lanes_.busy_per_thread() : 0;
    reports_[0].messages = out_.messages;
    reports_[0].bytes_sent = out_.bytes_sent;
    finish_[0] = root_renders_ ? root_finish_ : result_->render_seconds;
    for (int r = 0; r < ranks_; ++r) {
      RankStats s;
      s.rank = r;
      s.host = cluster_.HostOf(r);
      s.threads = info_[r].threads;
      s.rows = reports_[r].rows;
      s.traced_pixels = reports_[r].stats.traced_pixels;
      s.busy_seconds = reports_[r].busy_seconds;
      s.finish_seconds = finish_[r];
      s.idle_seconds = std::max(0.0, result_->render_seconds - s.busy_seconds);
      result_->per_rank.push_back(s);
      result_->stats += reports_[r].stats;
      result_->messages += reports_[r].messages;
      result_->bytes_sent += reports_[r].bytes_sent;
    }
    if (!options_.progress) return;
    for (const RankStats& s : result_->per_rank) {
      if (s.rank == 0 && !root_renders_) continue;
      std::fprintf(
          stderr,
          "rank %d (%s, %d thread%s): %lld rows, finished at %.3f s, busy %.3f s, idle %.3f s\n",
          s.rank, s.host.c_str(), s.threads, s.threads == 1 ? "" : "s",
          static_cast<long long>(s.rows), s.finish_seconds, s.busy_seconds, s.idle_seconds);
    }
  }

  const Interpolator& bands_;
  const RunOptions& options_;
  Cluster& cluster_;
  const std::vector<RankInfo>& info_;
  const std::vector<int>& todo_;
  Journal* const journal_;
  const double t0_;
  FrameResult* const result_;
  const int ranks_, count_;
  const bool root_renders_;
  Progress progress_;
  BandQueue queue_;
  Outgoing out_;
  RenderLanes lanes_;
  int total_threads_ = 0;
  int next_ = 0;  // first position not yet handed out (dynamic)
  int64_t rows_expected_ = 0, rows_got_ = 0;
  Incoming incoming_;
  WorkerWatch watch_;
  std::vector<double> finish_;
  std::vector<RankReport> reports_;
  double root_finish_ = 0, last_row_at_ = 0;
  std::string bytes_;  // the message being handled
};

}  // namespace

void RunRoot(const Interpolator& bands, const RunOptions& options, Cluster& cluster,
             const std::vector<RankInfo>& info, const std::vector<int>& todo, Journal* journal,
             double t0, FrameResult* result) {
  Root(bands, options, cluster, info, todo, journal, t0, result).Run();
}

}  // namespace rowtrace
