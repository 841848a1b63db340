#include "cluster/cluster.h"

#include <mpi.h>
#include <sched.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <mutex>
#include <thread>

#include "cluster/launch.h"
#include "cluster/mpi_link.h"
#include "core/error.h"
#include "core/fnv1a.h"
#include "core/progress.h"

namespace rowtrace {
namespace {

constexpr int kHostBytes = 256;
constexpr int kTagAgree = 100;

// MPI_Bcast counts are ints: send large buffers in slices.
void BroadcastBytes(std::string* bytes, bool root) {
  uint64_t size = root ? bytes->size() : 0;
  MPI_Bcast(&size, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  if (!root) bytes->assign(size, '\0');
  constexpr uint64_t kSlice = 1u << 30;
  for (uint64_t at = 0; at < size; at += kSlice) {
    const int n = static_cast<int>(std::min(kSlice, size - at));
    MPI_Bcast(bytes->data() + at, n, MPI_BYTE, 0, MPI_COMM_WORLD);
  }
}

// A hash of the set of CPUs this process may run on.
uint64_t AllowedCpusHash() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return 0;
  return Fnv1a(&set, sizeof set);
}

}  // namespace

int AllowedCpus() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return 0;
  return CPU_COUNT(&set);
}

std::string HostName() {
  char host[kHostBytes] = {};
  if (::gethostname(host, sizeof host - 1) != 0) return "localhost";
  return host;
}

Cluster::Cluster() : host_(HostName()) {
  const auto env = [](const char* name) -> const char* { return std::getenv(name); };
  launch_problem_ = LaunchProblem(env, 0);
  if (!launch_problem_.empty()) return;
  if (!LaunchedByMpirun()) {
    launch_problem_ = LaunchProblem(env, 1);  // a foreign launcher that set only a size
    return;
  }
  const double t0 = WallSeconds();
  int provided = 0;
  // Only the main thread talks MPI; rendering threads never do.
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  distributed_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  MPI_Comm local;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &local);
  MPI_Comm_size(local, &ranks_on_host_);
  // Ranks bound to the same CPUs share them; ranks bound apart do not.
  const uint64_t cpus = AllowedCpusHash();
  std::vector<uint64_t> local_cpus(static_cast<size_t>(ranks_on_host_));
  MPI_Allgather(&cpus, 1, MPI_UINT64_T, local_cpus.data(), 1, MPI_UINT64_T, local);
  ranks_sharing_cpus_ = static_cast<int>(std::count(local_cpus.begin(), local_cpus.end(), cpus));
  MPI_Comm_free(&local);
  launch_problem_ = LaunchProblem(env, size_);

  char mine[kHostBytes] = {};
  std::strncpy(mine, host_.c_str(), kHostBytes - 1);
  std::vector<char> all(is_root() ? static_cast<size_t>(kHostBytes) * size_ : 0);
  MPI_Gather(mine, kHostBytes, MPI_CHAR, all.data(), kHostBytes, MPI_CHAR, 0, MPI_COMM_WORLD);
  if (is_root())
    for (int r = 0; r < size_; ++r)
      hosts_.emplace_back(all.data() + static_cast<size_t>(r) * kHostBytes);
  startup_seconds_ = WallSeconds() - t0;
}

Cluster::~Cluster() {
  if (!distributed_) return;
  // MPI_Finalize waits for every rank. One that freezes after the job's last message would
  // hold it for ever: past the rank timeout the root says so and leaves, which ends the job.
  std::mutex m;
  std::condition_variable cv;
  bool finalized = false;
  std::thread watchdog;
  if (is_root())
    watchdog = std::thread([&] {
      std::unique_lock<std::mutex> lock(m);
      if (cv.wait_for(lock, std::chrono::duration<double>(RankTimeout()),
                      [&] { return finalized; }))
        return;
      std::fprintf(stderr,
                   "error: a rank stopped answering as the job ended; its outputs are whole\n");
      std::fflush(stderr);
      std::_Exit(kExitFrozenRank);
    });
  MPI_Finalize();
  if (watchdog.joinable()) {
    {
      std::lock_guard<std::mutex> lock(m);
      finalized = true;
    }
    cv.notify_all();
    watchdog.join();
  }
}

void Cluster::EndIfFrozen(const std::string& outputs) {
  if (frozen_.empty()) return;
  Abort(frozen_ + ": " + outputs + " whole and written, and the job ends without it (exit " +
            std::to_string(kExitFrozenRank) + ")",
        kExitFrozenRank);
}

const std::string& Cluster::HostOf(int rank) const {
  if (is_root() && rank >= 0 && rank < static_cast<int>(hosts_.size())) return hosts_[rank];
  return host_;
}

std::string Cluster::RankName(int rank) const {
  return "rank " + std::to_string(rank) + " on " + HostOf(rank);
}

int Cluster::Lowest(int value) {
  if (!distributed_) return value;
  int lowest = value;
  MPI_Allreduce(&value, &lowest, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  return lowest;
}

int Cluster::Agree(int exit_code, const std::string& message) {
  if (!distributed_) {
    if (exit_code != 0) throw Error(message, exit_code);
    return 0;
  }
  std::vector<int> codes(is_root() ? size_ : 0);
  MPI_Gather(&exit_code, 1, MPI_INT, codes.data(), 1, MPI_INT, 0, MPI_COMM_WORLD);
  int verdict[2] = {-1, 0};  // first failed rank, its exit code
  if (is_root())
    for (int r = 0; r < size_; ++r)
      if (codes[r] != 0) {
        verdict[0] = r;
        verdict[1] = codes[r];
        break;
      }
  MPI_Bcast(verdict, 2, MPI_INT, 0, MPI_COMM_WORLD);
  if (verdict[0] < 0) return 0;
  std::string text = message;
  if (verdict[0] > 0) {
    if (rank_ == verdict[0]) {
      MPI_Send(message.data(), static_cast<int>(message.size()), MPI_CHAR, 0, kTagAgree,
               MPI_COMM_WORLD);
    } else if (is_root()) {
      MPI_Status status;
      MPI_Probe(verdict[0], kTagAgree, MPI_COMM_WORLD, &status);
      int n = 0;
      MPI_Get_count(&status, MPI_CHAR, &n);
      text.assign(static_cast<size_t>(n), '\0');
      MPI_Recv(text.data(), n, MPI_CHAR, verdict[0], kTagAgree, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      text = RankName(verdict[0]) + ": " + text;
    }
  }
  // The root says it before anyone leaves: once a rank exits non-zero, mpirun may kill
  // the others, the root included, before its line is out.
  if (is_root()) {
    std::fprintf(stderr, "error: %s\n", text.c_str());
    std::fflush(stderr);
  }
  MPI_Barrier(MPI_COMM_WORLD);
  return verdict[1];
}

void Cluster::ShareBytes(std::string* bytes) {
  if (distributed_) BroadcastBytes(bytes, is_root());
}

void Cluster::WaitQuietly(int sleep_us) {
  if (!distributed_) return;
  MPI_Request request;
  MPI_Ibarrier(MPI_COMM_WORLD, &request);
  int done = 0;
  for (MPI_Test(&request, &done, MPI_STATUS_IGNORE); !done;
       MPI_Test(&request, &done, MPI_STATUS_IGNORE))
    std::this_thread::sleep_for(std::chrono::microseconds(sleep_us));
}

void Cluster::Abort(const std::string& line, int exit_code) {
  std::fprintf(stderr, "error: %s\n", line.c_str());
  std::fflush(stderr);
  if (distributed_) MPI_Abort(MPI_COMM_WORLD, exit_code);
  std::_Exit(exit_code);
}

}  // namespace rowtrace
