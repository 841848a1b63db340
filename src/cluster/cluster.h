// The MPI job this process belongs to, if any. Started only when an MPI launcher started
// the process, so a plain run never pays for MPI_Init. Everything MPI goes through here and
// through RenderFrame; the rest of rowtrace never sees mpi.h.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace rowtrace {

class Cluster {
 public:
  Cluster();   // MPI_Init_thread when LaunchedByMpirun()
  ~Cluster();  // MPI_Finalize
  Cluster(const Cluster&) = delete;
  Cluster& operator=(const Cluster&) = delete;

  bool distributed() const { return distributed_; }
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool is_root() const { return rank_ == 0; }
  const std::string& host() const { return host_; }
  int ranks_on_host() const { return ranks_on_host_; }
  // Ranks on this host that may run on exactly the CPUs this one may (itself included):
  // they share those CPUs' threads.
  int ranks_sharing_cpus() const { return ranks_sharing_cpus_; }
  // Non-empty when the launcher started copies of rowtrace that are not one MPI job
  // (LaunchProblem): rendering must not start.
  const std::string& launch_problem() const { return launch_problem_; }
  double startup_seconds() const { return startup_seconds_; }

  // Collective. Every rank says whether its last step failed (exit code, message). If any
  // did, every rank returns the first failure's exit code, to leave quietly, once the root
  // has printed its one error line (naming the rank and host when it was not the root).
  // Returns 0 when none failed. Outside an MPI job a failure is thrown as Error.
  int Agree(int exit_code, const std::string& message);

  // Collective: the lowest of every rank's `value`, on every rank.
  int Lowest(int value);

  // Collective: the root's `bytes` replace every other rank's.
  void ShareBytes(std::string* bytes);

  // Collective: returns once every rank has called it. A rank waiting here sleeps rather
  // than polls, leaving its CPUs to the root while the root loads the scene; it looks
  // again every `sleep_us` microseconds.
  void WaitQuietly(int sleep_us = 2000);

  // Prints `line` on stderr and ends the whole job with `exit_code`, from any rank.
  [[noreturn]] void Abort(const std::string& line, int exit_code);

  // The root's note that ranks stopped answering after their last band, which it rendered
  // without: the outputs are whole, and the job ends with EndIfFrozen once they are written.
  void NoteFrozen(const std::string& line) { frozen_ = line; }
  const std::string& frozen() const { return frozen_; }
  // When a rank froze: says so, that the outputs are whole, and ends the job with
  // kExitFrozenRank (MPI_Finalize would wait for the frozen rank for ever).
  void EndIfFrozen(const std::string& outputs);

  // The host each rank runs on; known on the root only (others see their own).
  const std::string& HostOf(int rank) const;
  // "rank N on HOST": how messages name a rank.
  std::string RankName(int rank) const;

 private:
  bool distributed_ = false;
  int rank_ = 0;
  int size_ = 1;
  int ranks_on_host_ = 1;
  int ranks_sharing_cpus_ = 1;
  std::string launch_problem_;
  std::string host_;
  double startup_seconds_ = 0;
  std::vector<std::string> hosts_;
  std::string frozen_;
};

// The exit status of a job whose outputs are whole but that had to end without a rank that
// stopped answering after its last band (docs/cluster.md, "Failures").
constexpr int kExitFrozenRank = 3;

std::string HostName();
// How many CPUs this process may run on (sched_getaffinity: taskset, cgroups, mpirun's
// binding); 0 when it cannot be read.
int AllowedCpus();

}  // namespace rowtrace
