// A worker rank: its main thread receives work, feeds the render lanes, and sends every
// finished band to the root; it reports once its last band has left.
#include <thread>

#include "cluster/mpi_roles.h"
#include "cluster/render_lanes.h"
#include "cluster/schedule.h"
#include "cluster/wire.h"
#include "core/progress.h"

namespace rowtrace {
namespace {

class Worker {
 public:
  Worker(const Interpolator& bands, const RunOptions& options, Cluster& cluster, int threads,
         const std::vector<int>& todo)
      : bands_(bands),
        options_(options),
        cluster_(cluster),
        threads_(threads),
        todo_(todo),
        lanes_(bands, queue_, threads, LaneOutput{true, options.wire, 0, nullptr, nullptr},
               options.TracksOrigins()) {}

  void Run() {
    TakeFixedShare();
    lanes_.Start();
    // Under dynamic, rank 0 sends the first chunk unasked.
    asked_ = options_.schedule == Schedule::kDynamic;
    no_more_ = options_.schedule != Schedule::kDynamic;
    out_.last_send = WallSeconds();
    for (;;) {
      const bool lanes_done =
          lanes_.done();  // read first: every band finished before it is taken below
      bool active = SendFinishedBands();
      out_.Poll();
      StopOnLaneFailure(cluster_, lanes_, &failure_, &failure_code_);
      AskAhead();
      active |= ReceiveChunks();
      if (lanes_done && out_.empty()) break;
      if (WallSeconds() - out_.last_send > kHeartbeatSeconds)
        out_.Send(std::string(), 0, kTagHeartbeat);
      if (!active) lanes_.WaitForBand(Poll(asked_ ? kWorkerWaitingPollUs : kWorkerIdlePollUs));
    }
    lanes_.Join();
    SendFinalReport(lanes_, out_, rows_sent_);
  }

 private:
  // The paper's job block (by a blocking send from the root) or the interleaved share:
  // all of this rank's work, known before it starts.
  void TakeFixedShare() {
    if (options_.schedule == Schedule::kPaper) {
      const JobBlock job = DecodeJobBlock(ReceiveBlocking(0, kTagJob));
      if (job.settings != options_.settings || job.scene_hash != options_.scene_hash ||
          job.width != bands_.width() || job.height != bands_.height() || job.begin < 0 ||
          job.end > static_cast<int>(todo_.size())) {
        failure_ = "job block does not match this rank's scene and settings (" + job.settings + ")";
        failure_code_ = 1;
      } else {
        for (int i = job.begin; i < job.end; ++i) queue_.Add(todo_[i]);
      }
      queue_.Close();
    } else if (options_.schedule == Schedule::kInterleaved) {
      for (int i = 0; i < static_cast<int>(todo_.size()); ++i)
        if (InterleavedOwns(i, cluster_.rank(), cluster_.size())) queue_.Add(todo_[i]);
      queue_.Close();
    }
  }

  // Every band finished since the last pass goes in one message.
  bool SendFinishedBands() {
    std::string message;
    bool any = false;
    for (FinishedBand& f : lanes_.Take()) {
      any = true;
      rows_sent_ += bands_.RowsIn(f.band);
      message += f.message;
    }
    if (message.empty()) return any;
    if (options_.schedule == Schedule::kPaper) {
      MPI_Send(message.data(), static_cast<int>(message.size()), MPI_BYTE, 0, kTagBands,
               MPI_COMM_WORLD);
      out_.Count(message.size());
    } else {
      out_.Send(std::move(message), 0, kTagBands);
    }
    return true;
  }

  void AskAhead() {
    if (no_more_ || asked_ ||
        queue_.Unstarted() > static_cast<size_t>(RequestAheadThreshold(threads_)))
      return;
    out_.Send(std::string(), 0, kTagRequest);
    asked_ = true;
  }

  bool ReceiveChunks() {
    bool any = false;
    MPI_Status status;
    std::string bytes;
    while (Receive(0, kTagChunk, &status, &bytes)) {
      any = true;
      int begin, end;
      DecodeSpan(bytes, &begin, &end);
      asked_ = false;
      if (begin == end) {
        no_more_ = true;
        queue_.Close();
      }
      for (int i = begin; i < end && i < static_cast<int>(todo_.size()); ++i) queue_.Add(todo_[i]);
    }
    return any;
  }

  const Interpolator& bands_;
  const RunOptions& options_;
  Cluster& cluster_;
  const int threads_;
  const std::vector<int>& todo_;
  BandQueue queue_;
  Outgoing out_;
  RenderLanes lanes_;
  std::string failure_;
  int failure_code_ = 0;
  bool asked_ = false, no_more_ = false;
  int64_t rows_sent_ = 0;
};

}  // namespace

void RunWorker(const Interpolator& bands, const RunOptions& options, Cluster& cluster, int threads,
               const std::vector<int>& todo, FrameResult* result) {
  Worker(bands, options, cluster, threads, todo).Run();
  result->is_root = false;
}

}  // namespace rowtrace
