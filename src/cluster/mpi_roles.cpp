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

void AbortOnSilentRanks(Cluster& cluster, const std::vector<bool>& done, const Incoming& incoming,
                        double timeout) {
  const double now = WallSeconds();
  for (size_t r = 1; r < done.size(); ++r)
    if (!done[r] && incoming.Silent(static_cast<int>(r), now, timeout)) {
      char line[128];
      std::snprintf(line, sizeof line, " stopped answering: nothing heard from it for %.0f s",
                    now - incoming.last_heard(static_cast<int>(r)));
      cluster.Abort(cluster.RankName(static_cast<int>(r)) + line, 1);
    }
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
  MPI_Barrier(MPI_COMM_WORLD);
}

}  // namespace rowtrace
