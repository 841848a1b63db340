// What the MPI roles of a frame (mpi_root.cpp, mpi_worker.cpp) and of a carried sequence
// (frame_sequence.cpp) share: how a failure or a silent rank ends the job, and a worker's
// final report.
#include "cluster/mpi_roles.h"

#include <mpi.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "cluster/wire.h"
#include "core/progress.h"

namespace rowtrace {

void AbortWithWorkerFailure(Cluster& cluster, int src, const std::string& bytes) {
  int code = 0;
  std::string message;
  ParseFailure(bytes, &code, &message);
  cluster.Abort(cluster.RankName(src) + ": " + message, code);
}

namespace {
enum WorkerState : uint8_t { kWorking, kReported, kFrozen, kGone };
}  // namespace

WorkerWatch::WorkerWatch(Cluster& cluster, const Incoming& incoming)
    : cluster_(cluster),
      incoming_(incoming),
      timeout_(RankTimeout()),
      outstanding_(static_cast<size_t>(cluster.size()), 0),
      state_(static_cast<size_t>(cluster.size()), kWorking) {}

void WorkerWatch::Reported(int worker) {
  if (state_[worker] != kWorking) return;
  state_[worker] = kReported;
  ++finished_;
}

void WorkerWatch::Check() {
  const double now = WallSeconds();
  // A worker that reported waits for kTagFinish sending heartbeats: it is watched too.
  for (size_t r = 1; r < state_.size(); ++r) {
    if (state_[r] == kFrozen || state_[r] == kGone ||
        !incoming_.Silent(static_cast<int>(r), now, timeout_))
      continue;
    if (outstanding_[r] > 0) {
      char line[160];
      std::snprintf(line, sizeof line, " stopped answering: nothing heard from it for %.0f s",
                    now - incoming_.last_heard(static_cast<int>(r)));
      cluster_.Abort(cluster_.RankName(static_cast<int>(r)) + line, 1);
    }
    if (state_[r] == kWorking) ++finished_;
    state_[r] = kFrozen;
    ++gone_;
    frozen_.push_back(static_cast<int>(r));
  }
}

void WorkerWatch::SaidGoodbye(int worker) {
  if (state_[worker] != kReported) return;
  state_[worker] = kGone;
  ++gone_;
}

void WorkerWatch::SendFinish() {
  for (size_t r = 1; r < state_.size(); ++r)
    if (state_[r] == kReported)
      MPI_Send(nullptr, 0, MPI_BYTE, static_cast<int>(r), kTagFinish, MPI_COMM_WORLD);
}

void WorkerWatch::SendRelease() {
  if (!frozen_.empty()) return;
  for (size_t r = 1; r < state_.size(); ++r)
    if (state_[r] == kGone)
      MPI_Send(nullptr, 0, MPI_BYTE, static_cast<int>(r), kTagRelease, MPI_COMM_WORLD);
}

void NoteFrozenRanks(Cluster& cluster, const std::vector<int>& frozen) {
  if (frozen.empty()) return;
  std::string names;
  for (size_t i = 0; i < frozen.size(); ++i)
    names += (i == 0 ? "" : i + 1 == frozen.size() ? " and " : ", ") + cluster.RankName(frozen[i]);
  cluster.NoteFrozen(names + (frozen.size() == 1 ? " stopped" : " each stopped") +
                     " answering after its last band");
}

void StopOnLaneFailure(Cluster& cluster, RenderLanes& lanes, std::string* failure, int* code) {
  if (failure->empty()) lanes.failed(failure, code);
  if (failure->empty()) return;
  const std::string text = FailureText(*code, *failure);
  MPI_Send(text.data(), static_cast<int>(text.size()), MPI_BYTE, 0, kTagFailed, MPI_COMM_WORLD);
  std::this_thread::sleep_for(std::chrono::seconds(10));
  cluster.Abort(cluster.RankName(cluster.rank()) + ": " + *failure, *code);
}

void SendFinalReport(const RenderLanes& lanes, const Outgoing& out, int64_t rows) {
  RankReport report;
  report.rows = rows;
  report.stats = lanes.stats();
  report.busy_seconds = lanes.busy_per_thread();
  report.messages = out.messages + 1;
  // The report counts its own bytes: encoded once to learn its size.
  report.bytes_sent = out.bytes_sent + EncodeReport(report).size();
  const std::string final_report = EncodeReport(report);
  MPI_Send(final_report.data(), static_cast<int>(final_report.size()), MPI_BYTE, 0, kTagDone,
           MPI_COMM_WORLD);
  // Not a barrier: the root must see a rank that freezes now, which a barrier hid until it
  // hung the job's end (and MPI_Finalize) for ever.
  double last_sent = WallSeconds();
  for (;;) {
    int flag = 0;
    MPI_Iprobe(0, kTagFinish, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE);
    if (flag) {
      MPI_Recv(nullptr, 0, MPI_BYTE, 0, kTagFinish, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      MPI_Send(nullptr, 0, MPI_BYTE, 0, kTagGoodbye, MPI_COMM_WORLD);
      break;
    }
    if (WallSeconds() - last_sent > kHeartbeatSeconds) {
      MPI_Send(nullptr, 0, MPI_BYTE, 0, kTagHeartbeat, MPI_COMM_WORLD);
      last_sent = WallSeconds();
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  // Where another rank froze, the root's MPI_Abort ends this process here.
  for (;;) {
    int flag = 0;
    MPI_Iprobe(0, kTagRelease, MPI_COMM_WORLD, &flag, MPI_STATUS_IGNORE);
    if (flag) {
      MPI_Recv(nullptr, 0, MPI_BYTE, 0, kTagRelease, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      return;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

}  // namespace rowtrace
