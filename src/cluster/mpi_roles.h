// The two roles of an MPI frame, after the set-up in frame_mpi.cpp: the root hands out
// work and gathers, journals and reports the rows; a worker renders what it is given.
#pragma once

#include <vector>

#include "cluster/cluster.h"
#include "cluster/frame.h"
#include "cluster/journal.h"
#include "cluster/mpi_link.h"
#include "cluster/render_lanes.h"

namespace rowtrace {

// `todo` lists the bands still to render, the same on every rank; `info` every rank's
// RankInfo; `t0` the MPI_Wtime at which the render starts.
void RunRoot(const Interpolator& bands, const RunOptions& options, Cluster& cluster,
             const std::vector<RankInfo>& info, const std::vector<int>& todo, Journal* journal,
             double t0, FrameResult* result);
void RunWorker(const Interpolator& bands, const RunOptions& options, Cluster& cluster, int threads,
               const std::vector<int>& todo, FrameResult* result);

// The same for a sequence (RenderSequence): `options` are the job's, `startup` the seconds
// before its render began (the first frame's set-up).
void RunSequenceRoot(int count, const FrameProvider& frame_at, const FrameSink& sink,
                     const RunOptions& options, Cluster& cluster, const std::vector<RankInfo>& info,
                     double startup);
void RunSequenceWorker(const FrameProvider& frame_at, const RunOptions& options, Cluster& cluster,
                       int threads);

// What the frame's and the sequence's roles share.
// The root ends the job with the line a worker's kTagFailed message `bytes` carries.
[[noreturn]] void AbortWithWorkerFailure(Cluster& cluster, int src, const std::string& bytes);
// What the root knows of each worker: the rows handed to it and not yet received, whether
// its final report is in, and whether it fell silent. A worker silent past the timeout
// (Incoming::Silent) that holds rows ends the job: they are lost. One that holds none has
// sent its last band and froze after it: the render goes on without it, and the job ends,
// once every row is in and written, with kExitFrozenRank and FrozenLine's line.
class WorkerWatch {
 public:
  WorkerWatch(Cluster& cluster, const Incoming& incoming);
  void Handed(int worker, int64_t rows) { outstanding_[worker] += rows; }
  void Received(int worker, int64_t rows) { outstanding_[worker] -= rows; }
  void Reported(int worker);  // its final report is in
  // Aborts for a worker silent past the timeout with rows outstanding; marks one without.
  void Check();
  // Every worker has reported or froze.
  bool AllFinished() const { return finished_ == static_cast<int>(outstanding_.size()) - 1; }
  // Tells every worker that reported that the job ends (kTagFinish): they wait for it,
  // still sending heartbeats, and answer kTagGoodbye, so that one frozen after its report
  // is seen too, and named, before the job ends.
  void SendFinish();
  void SaidGoodbye(int worker);
  // Once every worker said goodbye and none froze, lets them into MPI_Finalize
  // (kTagRelease). Where one froze the root ends the job with MPI_Abort instead, and the
  // others must not be in MPI_Finalize then: Open MPI's mpirun can hang on that race,
  // after every process is gone.
  void SendRelease();
  // Every worker that reported has said goodbye or froze.
  bool AllGone() const { return gone_ == static_cast<int>(state_.size()) - 1; }
  const std::vector<int>& frozen() const { return frozen_; }

 private:
  Cluster& cluster_;
  const Incoming& incoming_;
  const double timeout_;
  std::vector<int64_t> outstanding_;
  std::vector<uint8_t> state_;  // kWorking, kReported, kFrozen
  std::vector<int> frozen_;
  int finished_ = 0, gone_ = 0;
};

// Tells `cluster` (Cluster::NoteFrozen) of the ranks that froze after their last band.
void NoteFrozenRanks(Cluster& cluster, const std::vector<int>& frozen);
// A worker whose lanes failed tells the root, which prints the line and ends the job; if
// the root cannot, the worker ends it after 10 s. `failure` keeps the first failure.
void StopOnLaneFailure(Cluster& cluster, RenderLanes& lanes, std::string* failure, int* code);
// A worker's last message, its RankReport of `rows` sent; then it waits for the root's
// kTagFinish, sending heartbeats meanwhile, says goodbye, and waits for kTagRelease.
void SendFinalReport(const RenderLanes& lanes, const Outgoing& out, int64_t rows);

}  // namespace rowtrace
