// The frame across MPI ranks: the set-up every rank goes through before the render. On
// every rank the main thread does all the talking (MPI is initialised FUNNELED) while
// render lanes work from a local queue (mpi_root.cpp, mpi_worker.cpp).
#include <mpi.h>

#include <algorithm>
#include <cstdio>
#include <thread>

#include "cluster/cluster.h"
#include "cluster/frame_internal.h"
#include "cluster/mpi_roles.h"
#include "core/error.h"
#include "core/fnv1a.h"
#include "core/progress.h"

namespace rowtrace {
namespace {

// What this rank says of itself. By default it renders with the CPUs it may run on,
// shared with the ranks bound to the same ones.
RankInfo MyRankInfo(const RunOptions& options, const Cluster& cluster) {
  RankInfo mine;
  mine.cores_bound = AllowedCpus();
  const int cpus = mine.cores_bound > 0
                       ? mine.cores_bound
                       : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  mine.threads = options.threads > 0
                     ? options.threads
                     : std::max(1, cpus / std::max(1, cluster.ranks_sharing_cpus()));
  mine.scene_hash = options.scene_hash;
  mine.settings_hash = Fnv1a(options.settings);
  return mine;
}

// The first rank that loaded another scene or has other settings than the root, as the
// line that stops the job; empty when all agree.
std::string Disagreement(const std::vector<RankInfo>& info, const Cluster& cluster) {
  for (size_t r = 1; r < info.size(); ++r) {
    if (info[r].scene_hash != info[0].scene_hash) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "loaded a different scene (hash %016llx; rank 0 has %016llx)",
                    static_cast<unsigned long long>(info[r].scene_hash),
                    static_cast<unsigned long long>(info[0].scene_hash));
      return cluster.RankName(static_cast<int>(r)) + " " + buf;
    }
    if (info[r].settings_hash != info[0].settings_hash)
      return cluster.RankName(static_cast<int>(r)) +
             " was started with other render settings than rank 0";
  }
  return "";
}

void WarnAboutBoundRanks(const std::vector<RankInfo>& info, const Cluster& cluster) {
  for (size_t r = 0; r < info.size(); ++r)
    if (info[r].cores_bound > 0 && info[r].cores_bound < info[r].threads)
      std::fprintf(
          stderr,
          "warning: %s runs %d threads bound to %d core%s; start mpirun with --bind-to none\n",
          cluster.RankName(static_cast<int>(r)).c_str(), info[r].threads, info[r].cores_bound,
          info[r].cores_bound == 1 ? "" : "s");
}

// The root's list of bands to render reaches every rank.
void ShareTodo(std::vector<int>* todo) {
  int count = static_cast<int>(todo->size());
  MPI_Bcast(&count, 1, MPI_INT, 0, MPI_COMM_WORLD);
  todo->resize(static_cast<size_t>(count));
  if (count > 0) MPI_Bcast(todo->data(), count, MPI_INT, 0, MPI_COMM_WORLD);
}

FrameResult RenderFrameMpi(const Interpolator& bands, const RunOptions& options, Cluster& cluster) {
  const double t_setup = WallSeconds();
  FrameResult result;
  result.ranks = cluster.size();
  result.schedule = options.schedule;

  const RankInfo mine = MyRankInfo(options, cluster);
  std::vector<RankInfo> info(cluster.is_root() ? cluster.size() : 0);
  MPI_Gather(&mine, sizeof mine, MPI_BYTE, info.data(), sizeof mine, MPI_BYTE, 0, MPI_COMM_WORLD);

  // The root checks every rank loaded the same scene with the same settings, and opens
  // the journal; any problem stops all ranks before the render.
  std::vector<int> todo;
  std::unique_ptr<Journal> journal;
  int code = 0;
  std::string message;
  if (cluster.is_root()) {
    PrepareFrameResult(bands, options, KeptForm(options) | DeliveredForm(options.wire), &result);
    message = Disagreement(info, cluster);
    if (!message.empty()) code = 1;
    if (code == 0) {
      try {
        journal = OpenCheckpoint(bands, options, &result.pixels, &result.origins, &todo,
                                 &result.resumed_rows);
      } catch (const Error& e) {
        code = e.exit_code();
        message = e.what();
      }
    }
    if (options.progress) WarnAboutBoundRanks(info, cluster);
  }
  // Only the root has checked anything here; the others agree to its verdict.
  if (const int failed = cluster.Agree(code, message)) {
    result.is_root = false;  // no rank writes anything
    result.exit_code = failed;
    return result;
  }
  ShareTodo(&todo);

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

bool CarriesFrames(const RunOptions& options, const Cluster& cluster) {
  // A journal holds one frame's rows, so a checkpointed sequence goes frame by frame.
  return cluster.distributed() && options.schedule == Schedule::kDynamic &&
         options.checkpoint.empty() && !options.keep_origins;
}

int RenderSequence(int count, const FrameProvider& frame_at, const FrameSink& sink,
                   const RunOptions& options, Cluster& cluster) {
  const double t_setup = WallSeconds();
  const RankInfo mine = MyRankInfo(options, cluster);
  std::vector<RankInfo> info(cluster.is_root() ? cluster.size() : 0);
  MPI_Gather(&mine, sizeof mine, MPI_BYTE, info.data(), sizeof mine, MPI_BYTE, 0, MPI_COMM_WORLD);
  std::string message;
  if (cluster.is_root()) {
    message = Disagreement(info, cluster);
    if (options.progress) WarnAboutBoundRanks(info, cluster);
  }
  if (const int failed = cluster.Agree(message.empty() ? 0 : 1, message)) return failed;
  MPI_Barrier(MPI_COMM_WORLD);
  const double startup = cluster.startup_seconds() + (WallSeconds() - t_setup);
  try {
    if (cluster.is_root())
      RunSequenceRoot(count, frame_at, sink, options, cluster, info, startup);
    else
      RunSequenceWorker(frame_at, options, cluster, mine.threads);
  } catch (const Error& e) {
    cluster.Abort(cluster.RankName(cluster.rank()) + ": " + e.what(), e.exit_code());
  } catch (const std::exception& e) {
    cluster.Abort(cluster.RankName(cluster.rank()) + ": " + e.what(), 1);
  }
  return 0;
}

FrameResult RenderFrame(const Interpolator& bands, const RunOptions& options, Cluster& cluster) {
  if (!cluster.distributed()) {
    FrameResult result = RenderFrameLocal(bands, options, options.threads);
    result.schedule = options.schedule;
    return result;
  }
  return RenderFrameMpi(bands, options, cluster);
}

}  // namespace rowtrace
