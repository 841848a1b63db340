// A sequence across MPI ranks, after the set-up in frame_mpi.cpp: one stream of (frame,
// band) units under the dynamic schedule. The root hands out the bands of one frame after
// another and assembles several frames at once; a worker renders whichever frames its
// chunks name. No rank waits for the others between frames.
#include <algorithm>
#include <cstdio>
#include <deque>
#include <map>
#include <memory>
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

// A worker sends its finished bands once this many have gathered (or its lanes would
// otherwise wait), and asks for its next chunk with this many a thread still unstarted.
// Carried, no rank waits on a frame's last band, so bands may wait to travel together.
constexpr size_t kBandsPerMessage = 8;

// A frame the root is handing out or assembling.
struct RootFrame {
  SequenceFrame source;
  FrameResult result;
  LaneFrame lane;  // for the root's own lanes
  int next = 0;    // first band not yet handed out
  int64_t rows_left = 0;
  double started = 0;  // MPI_Wtime of its first hand-out
  double last_row = 0;
};

enum class Handout { kGiven, kWait, kNone };

class SequenceRoot {
 public:
  SequenceRoot(int count, const FrameProvider& frame_at, const FrameSink& sink,
               const RunOptions& options, Cluster& cluster, const std::vector<RankInfo>& info,
               double startup)
      : count_(count),
        frame_at_(frame_at),
        sink_(sink),
        options_(options),
        cluster_(cluster),
        info_(info),
        startup_(startup),
        ranks_(cluster.size()),
        lanes_(queue_, info[0].threads),
        incoming_(ranks_),
        watch_(cluster, incoming_) {
    for (const RankInfo& r : info) total_threads_ += r.threads;
  }

  void Run() {
    for (int w = 1; w < ranks_; ++w) AnswerRequest(w);  // first chunks, unasked
    lanes_.Start();
    for (;;) {
      const bool lanes_done =
          lanes_.done();  // read first: every band finished before it is taken below
      bool active = TakeOwnBands();
      FeedOwnQueue();
      active |= ReceiveMessages();
      SinkFinishedFrames();
      active |= AnswerWaiting();
      out_.Poll();
      watch_.Check();
      if (sunk_ == count_ && watch_.AllFinished() && lanes_done && out_.empty()) break;
      if (!active) lanes_.WaitForBand(Poll(RootPollUs(ranks_ - 1)));
    }
    lanes_.Join();
    watch_.SendFinish();
    while (!watch_.AllGone()) {
      if (!ReceiveMessages()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      watch_.Check();
    }
    NoteFrozenRanks(cluster_, watch_.frozen());
    watch_.SendRelease();
  }

 private:
  RootFrame& Open(int index) {
    std::unique_ptr<RootFrame>& slot = frames_[index];
    if (slot) return *slot;
    slot = std::make_unique<RootFrame>();
    RootFrame& f = *slot;
    f.source = frame_at_(index);
    const Interpolator& bands = *f.source.bands;
    PrepareFrameResult(bands, f.source.run, KeptForm(options_) | DeliveredForm(options_.wire),
                       &f.result);
    f.result.ranks = ranks_;
    f.result.schedule = Schedule::kDynamic;
    f.rows_left = bands.height();
    f.lane = LaneFrame{
        &bands, LaneOutput{false, options_.wire, KeptForm(options_), &f.result.pixels, nullptr},
        index};
    return f;
  }

  // The next chunk for a rank with `threads` threads: bands of the first frame with some
  // left, unless that frame lies past the live window.
  Handout NextChunk(int threads, int* frame, Span* span) {
    for (; hand_ < count_; ++hand_) {
      if (hand_ >= sunk_ + kLiveFrames) return Handout::kWait;
      RootFrame& f = Open(hand_);
      const int bands = f.source.bands->BandCount();
      if (f.next >= bands) continue;
      // Sized on the bands left in the live window, not in this frame alone: carried, a
      // frame's end needs no small chunks to even out the finish; the sequence's end does.
      const int later = std::min(count_ - hand_ - 1, kLiveFrames - 1) * bands;
      const int left = bands - f.next;
      const int n = std::min(left, DynamicChunk(left + later, threads, total_threads_));
      if (f.next == 0) f.started = MPI_Wtime();
      *frame = hand_;
      *span = Span{f.next, f.next + n};
      f.next += n;
      return Handout::kGiven;
    }
    return Handout::kNone;
  }

  // A worker's request, answered now, or kept until the window moves on.
  void AnswerRequest(int worker) {
    int frame = 0;
    Span span;
    switch (NextChunk(info_[worker].threads, &frame, &span)) {
      case Handout::kGiven: {
        const Interpolator& bands = *frames_.at(frame)->source.bands;
        for (int b = span.begin; b < span.end; ++b) watch_.Handed(worker, bands.RowsIn(b));
        out_.Send(EncodeFrameSpan(frame, span.begin, span.end), worker, kTagFrameChunk);
        break;
      }
      case Handout::kNone:
        out_.Send(EncodeFrameSpan(0, 0, 0), worker, kTagFrameChunk);
        break;
      case Handout::kWait:
        waiting_.push_back(worker);
        break;
    }
  }

  bool AnswerWaiting() {
    if (waiting_.empty()) return false;
    const size_t before = waiting_.size();
    std::deque<int> waiting;
    waiting.swap(waiting_);
    for (int w : waiting) AnswerRequest(w);  // those still waiting go back in order
    return waiting_.size() < before;
  }

  // The root takes chunks for its own lanes as a worker would ask for them.
  void FeedOwnQueue() {
    if (queue_.closed() ||
        queue_.Unstarted() > static_cast<size_t>(RequestAheadThreshold(info_[0].threads)))
      return;
    int frame = 0;
    Span span;
    switch (NextChunk(info_[0].threads, &frame, &span)) {
      case Handout::kGiven:
        for (int b = span.begin; b < span.end; ++b) queue_.Add(b, &frames_.at(frame)->lane);
        break;
      case Handout::kNone:
        queue_.Close();
        break;
      case Handout::kWait:
        break;
    }
  }

  void RowsArrived(int index, int band, uint64_t rays) {
    RootFrame& f = *frames_.at(index);
    f.rows_left -= f.source.bands->RowsIn(band);
    f.result.rays += rays;
    f.last_row = MPI_Wtime();
  }

  // Complete frames leave in order, as soon as the frames before them have.
  void SinkFinishedFrames() {
    for (auto it = frames_.find(sunk_); it != frames_.end() && it->second->rows_left <= 0;
         it = frames_.find(sunk_)) {
      RootFrame& f = *it->second;
      f.result.render_seconds = f.last_row - f.started;
      f.result.startup_seconds = sunk_ == 0 ? startup_ : 0;
      sink_(sunk_, f.source, std::move(f.result));
      frames_.erase(it);
      ++sunk_;
    }
  }

  bool TakeOwnBands() {
    bool any = false;
    for (const FinishedBand& f : lanes_.Take()) {
      any = true;
      if (options_.profile_bands)
        frames_.at(f.frame->index)->result.band_seconds[f.band] = f.seconds;
      RowsArrived(f.frame->index, f.band, f.rays);
    }
    std::string message;
    int code = 0;
    if (lanes_.failed(&message, &code)) cluster_.Abort(cluster_.RankName(0) + ": " + message, code);
    return any;
  }

  bool ReceiveMessages() {
    incoming_.Poll();
    int drained = 0, src = 0, tag = 0;
    for (; drained < 256 && incoming_.Take(&src, &tag, &bytes_); ++drained) {
      switch (tag) {
        case kTagFrameBands:
          OnBands(src);
          break;
        case kTagRequest:
          AnswerRequest(src);
          break;
        case kTagDone:
          watch_.Reported(src);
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
    int index = 0;
    std::vector<BandFacts> got;
    try {
      const std::string bands = SplitFrameBands(bytes_, &index);
      const auto it = frames_.find(index);
      if (it == frames_.end() || it->second->next == 0)
        throw RuntimeFailure("bands of frame " + std::to_string(index) +
                             ", which is not being rendered");
      got = AcceptBands(bands, &it->second->result.pixels, nullptr);
    } catch (const RuntimeFailure& e) {
      cluster_.Abort(cluster_.RankName(src) + " sent a bad message: " + e.what(), 1);
    }
    FrameResult& result = frames_.at(index)->result;
    for (const BandFacts& f : got) {
      watch_.Received(src, frames_.at(index)->source.bands->RowsIn(f.band));
      if (options_.profile_bands) {
        result.band_seconds[f.band] = f.seconds;
        result.band_bytes[f.band] = f.bytes;
      }
      RowsArrived(index, f.band, f.rays);
    }
  }

  const int count_;
  const FrameProvider& frame_at_;
  const FrameSink& sink_;
  const RunOptions& options_;
  Cluster& cluster_;
  const std::vector<RankInfo>& info_;
  const double startup_;
  const int ranks_;
  BandQueue queue_;
  Outgoing out_;
  RenderLanes lanes_;
  int total_threads_ = 0;
  std::map<int, std::unique_ptr<RootFrame>> frames_;  // live frames by index
  int hand_ = 0;                                      // the frame being handed out
  int sunk_ = 0;                                      // frames handed to the sink
  std::deque<int> waiting_;                           // workers whose request waits for the window
  Incoming incoming_;
  WorkerWatch watch_;
  std::string bytes_;  // the message being handled
};

// A frame a worker renders bands of.
struct WorkerFrame {
  SequenceFrame source;
  LaneFrame lane;
  int outstanding = 0;  // bands queued and not yet sent
};

class SequenceWorker {
 public:
  SequenceWorker(const FrameProvider& frame_at, const RunOptions& options, Cluster& cluster,
                 int threads)
      : frame_at_(frame_at),
        options_(options),
        cluster_(cluster),
        threads_(threads),
        lanes_(queue_, threads) {}

  void Run() {
    lanes_.Start();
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
      // While its queue holds bands, a worker lets finished ones gather into one message
      // and looks for its next chunk less often; it hurries only when its lanes may run dry.
      const bool starving = asked_ && queue_.Unstarted() == 0;
      if (!active)
        lanes_.WaitForBands(starving ? 1 : kBandsPerMessage,
                            Poll(starving ? kWorkerWaitingPollUs : kWorkerIdlePollUs));
    }
    lanes_.Join();
    SendFinalReport(lanes_, out_, rows_sent_);
  }

 private:
  WorkerFrame& Open(int index) {
    std::unique_ptr<WorkerFrame>& slot = frames_[index];
    if (slot) return *slot;
    slot = std::make_unique<WorkerFrame>();
    slot->source = frame_at_(index);
    slot->lane =
        LaneFrame{slot->source.bands, LaneOutput{true, options_.wire, 0, nullptr, nullptr}, index};
    return *slot;
  }

  // Chunks come in frame order, so a frame whose bands have all left is dropped once a
  // later frame's chunk has come (or no more will).
  void DropFinishedFrames() {
    for (auto it = frames_.begin(); it != frames_.end();)
      if (it->second->outstanding == 0 && (it->first < newest_ || no_more_))
        it = frames_.erase(it);
      else
        ++it;
  }

  // The bands finished since the last pass, one message a frame.
  bool SendFinishedBands() {
    std::map<int, std::string> messages;
    for (FinishedBand& f : lanes_.Take()) {
      const int index = f.frame->index;
      std::string& message = messages[index];
      if (message.empty()) message = FrameBandsHeader(index);
      message += f.message;
      rows_sent_ += f.frame->bands->RowsIn(f.band);
      --frames_.at(index)->outstanding;
    }
    for (auto& [index, message] : messages) out_.Send(std::move(message), 0, kTagFrameBands);
    DropFinishedFrames();
    return !messages.empty();
  }

  void AskAhead() {
    if (no_more_ || asked_ ||
        queue_.Unstarted() >
            static_cast<size_t>(kBandsPerMessage * RequestAheadThreshold(threads_)))
      return;
    out_.Send(std::string(), 0, kTagRequest);
    asked_ = true;
  }

  bool ReceiveChunks() {
    bool any = false;
    MPI_Status status;
    std::string bytes;
    while (Receive(0, kTagFrameChunk, &status, &bytes)) {
      any = true;
      asked_ = false;
      int index, begin, end;
      DecodeFrameSpan(bytes, &index, &begin, &end);
      if (begin == end) {
        no_more_ = true;
        queue_.Close();
        continue;
      }
      WorkerFrame& f = Open(index);
      if (end > f.source.bands->BandCount())
        throw RuntimeFailure("malformed frame chunk message (bands past the frame's end)");
      newest_ = std::max(newest_, index);
      f.outstanding += end - begin;
      for (int b = begin; b < end; ++b) queue_.Add(b, &f.lane);
    }
    if (any) DropFinishedFrames();
    return any;
  }

  const FrameProvider& frame_at_;
  const RunOptions& options_;
  Cluster& cluster_;
  const int threads_;
  BandQueue queue_;
  Outgoing out_;
  RenderLanes lanes_;
  std::map<int, std::unique_ptr<WorkerFrame>> frames_;  // live frames by index
  int newest_ = 0;
  std::string failure_;
  int failure_code_ = 0;
  bool asked_ = true;  // the root sends the first chunk unasked
  bool no_more_ = false;
  int64_t rows_sent_ = 0;
};

}  // namespace

void RunSequenceRoot(int count, const FrameProvider& frame_at, const FrameSink& sink,
                     const RunOptions& options, Cluster& cluster, const std::vector<RankInfo>& info,
                     double startup) {
  SequenceRoot(count, frame_at, sink, options, cluster, info, startup).Run();
}

void RunSequenceWorker(const FrameProvider& frame_at, const RunOptions& options, Cluster& cluster,
                       int threads) {
  SequenceWorker(frame_at, options, cluster, threads).Run();
}

}  // namespace rowtrace
