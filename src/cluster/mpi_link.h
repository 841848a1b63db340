// What the root and the workers of an MPI frame share: non-blocking sends, probing
// receives, failure messages, the timings of their main loops, and what each rank says
// of itself before the render.
#pragma once

#include <mpi.h>

#include <chrono>
#include <cstdint>
#include <list>
#include <string>
#include <vector>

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

// The messages of every other rank, received without waiting on any of them. Each is
// matched as soon as its envelope is in (MPI_Improbe) and lands while the caller's loop
// goes on (MPI_Imrecv). A blocking MPI_Recv of a message past the eager limit (64 KB over
// TCP) would hold that loop, and with it the watch on silent ranks, until the last byte had
// crossed the link: for ever, when the sender stops or its link stalls in between.
class Incoming {
 public:
  explicit Incoming(int ranks);
  // Matches the messages that have come and tests those arriving.
  void Poll();
  // The next message received whole, never ahead of an earlier one from its source.
  bool Take(int* source, int* tag, std::string* bytes);
  // Whether `rank` has not been heard from for `timeout` seconds, plus the time the oldest
  // of its messages still arriving would take at the slowest link allowed (as of Poll).
  bool Silent(int rank, double now, double timeout) const;
  double last_heard(int rank) const { return heard_[rank]; }

 private:
  struct Arriving {
    int source = 0, tag = 0;
    std::string bytes;
    MPI_Request request = MPI_REQUEST_NULL;
    bool in = false;
  };
  std::list<Arriving> arriving_;         // in the order they were matched
  std::vector<double> heard_;            // WallSeconds of each rank's last match or arrival
  std::vector<size_t> oldest_arriving_;  // bytes of each rank's oldest message arriving
  std::vector<uint64_t> blocked_;        // Take's: the pass a source was met arriving in
  uint64_t pass_ = 0;
};

// A rank whose message is arriving at this rate or faster is not silent: 1 Mbit/s, a
// fraction of the slowest link tested (5 Mbit/s into rank 0, shared by the workers).
constexpr double kSlowestLinkBytesPerSecond = 125e3;

// Receives a waiting message from `source` with `tag` (MPI_ANY_* allowed) into `bytes`;
// false, at once, when there is none. It waits for the message's data: only for small
// messages, whose data comes with the envelope (the root's chunks).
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
