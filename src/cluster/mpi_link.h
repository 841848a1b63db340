// What the root and the workers of an MPI frame share: non-blocking sends, probing
// receives, failure messages, the timings of their main loops, and what each rank says
// of itself before the render.
#pragma once

#include <mpi.h>

#include <chrono>
#include <cstdint>
#include <list>
#include <string>

namespace rowtrace {

// A worker that has sent nothing for this long sends a heartbeat.
constexpr double kHeartbeatSeconds = 0.5;

// An idle main loop waits for a finished band at most this long before it looks for MPI
// messages again (the intervals are in cluster/schedule.h, with the reasons for them).
inline std::chrono::microseconds Poll(int us) { return std::chrono::microseconds(us); }

// Seconds without a word from a rank before the root gives up on it
// (ROWTRACE_RANK_TIMEOUT, default 10).
double RankTimeout();

// Non-blocking sends whose buffers live until MPI is done with them; counts every
// message and byte, blocking sends included (Count).
class Outgoing {
 public:
  void Send(std::string bytes, int dest, int tag);
  void Count(size_t bytes);
  void Poll();  // frees the buffers of finished sends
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

// Receives a waiting message from `source` with `tag` (MPI_ANY_* allowed) into `bytes`;
// false, at once, when there is none.
bool Receive(int source, int tag, MPI_Status* status, std::string* bytes);
// Receives the next message from `source` with `tag`, waiting for it.
std::string ReceiveBlocking(int source, int tag);

// A failure as a worker sends it: the exit code, a space, the line.
std::string FailureText(int code, const std::string& message);
void ParseFailure(const std::string& text, int* code, std::string* message);

// What every rank tells the root before the render (one fixed-size record each).
struct RankInfo {
  int32_t threads = 1;
  int32_t cores_bound = 0;
  uint64_t scene_hash = 0;
  uint64_t settings_hash = 0;
};

}  // namespace rowtrace
