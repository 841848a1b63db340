// A discrete-event model of a rowtrace MPI job: rank 0 and its workers, their render
// threads, the nodes' cores and network links, replaying each schedule as the MPI code
// runs it (cluster/frame_mpi.cpp) with the same split and chunk rules (cluster/schedule.h).
// Fed with per-band costs measured by `rowtrace render --profile`, it predicts what cannot
// be run on one machine: hundreds of ranks on a cluster such as NeClus.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "cluster/schedule.h"

namespace rowtrace::sim {

// One kind of channel between two ranks. A message of b bytes holds the sender's and the
// receiver's end of the link for per_message + b / bandwidth each, and arrives `latency`
// after it started (cut-through: both ends overlap).
struct Network {
  std::string name;
  double latency = 0;      // seconds, one way
  double bandwidth = 0;    // bytes per second
  double per_message = 0;  // seconds of each end's time per message (MPI stack, matching)
  // Larger messages go by rendezvous: a blocking send of one returns only once the
  // receiver has matched it, so a worker's next row waits for rank 0's main loop.
  double eager_limit = 65536;  // bytes
};

// local (shared memory, as measured on this machine), 1gbe (NeClus), 10gbe, ib100; or a
// link given as BANDWIDTH[,LATENCY] in tc's units, such as "100mbit,200us" or "1gbit"
// (bit, kbit, mbit, gbit; latency in us, ms or s, 50 us when left off), with the
// per-message cost and eager limit of TCP (as 1gbe). Throws UsageError naming --network.
Network NetworkPreset(const std::string& name);
std::vector<std::string> NetworkPresetNames();

// Per-band render times of a real render, one thread's seconds per band.
struct Profile {
  std::vector<double> seconds;  // by band
  std::vector<int> rows;        // rows in each band
  std::vector<double> bytes;    // each band's bytes in a band message; empty when not given
  std::string wire;             // the wire those bytes were measured for
  int width = 0;                // pixels per row; 0 when the file does not say
  double Total() const;
  int Rows() const;
};

// Reads `rowtrace render --profile` output: a header naming at least band, rows and
// seconds (first_row, width and bytes are optional), then one line per band. Lines
// starting with '#' may carry "width=N" and "wire=NAME". Throws InputError with file:line
// on malformed input.
Profile ParseProfile(const std::string& text, const std::string& file);
Profile ReadProfile(const std::string& path);

struct Config {
  Schedule schedule = Schedule::kDynamic;
  int ranks = 1;           // MPI processes, rank 0 included (mpirun -np)
  int threads = 1;         // render threads per rank
  int ranks_per_node = 1;  // ranks fill nodes in order, rank 0's node first
  int cores_per_node = 2;  // threads beyond this on one node share its cores evenly
  Network network;         // between nodes
  Network local;           // between ranks of one node
  double cost_scale = 1;   // multiplies every band's cost (another CPU's speed)
  // Mean delay before a main loop notices a message from another rank: rank 0's, and a
  // worker's while it waits for a chunk. Negative: as the MPI code looks, half of its
  // interval (cluster/schedule.h: RootPollUs, kGatherOnlyPollUs, kWorkerWaitingPollUs).
  // A finished band wakes its rank's loop at once.
  double poll = -1;
  double worker_poll = -1;
  int width = 0;         // pixels per row, for the size of raw bands
  bool origins = false;  // bands carry the traced-pixel map (1 byte per pixel)
  // Bands weigh what the profile measured (its bytes column); without one, or with this
  // set, they travel raw: 12 bytes a pixel.
  bool raw_bands = false;
  int job_bytes = 200;  // the paper's job block: ints, hash and the settings line
};

struct Result {
  double seconds = 0;         // from the start to the last row at rank 0 (render_seconds)
  double serial_seconds = 0;  // all band costs on one thread, no messages
  double speedup = 0;         // serial_seconds / seconds
  double efficiency = 0;      // speedup per render thread the job holds (ranks x threads)
  int nodes = 1;
  int render_threads = 0;       // threads that render (none on rank 0 under paper)
  bool oversubscribed = false;  // some node runs more render threads than it has cores
  // Busy time of rank 0's incoming link (its node's network link when other nodes send
  // to it, else its shared-memory receive) over `seconds`.
  double link_utilisation = 0;
  double busy_seconds = 0;  // summed over render threads, at their real (shared) speed
  double wait_seconds = 0;  // thread-seconds idle before more work came (job, chunks)
  double tail_seconds = 0;  // thread-seconds idle after a thread's last band
  uint64_t messages = 0;
  uint64_t bytes = 0;
  int chunks = 0;              // dynamic: chunks handed out, rank 0's own included
  std::vector<double> finish;  // by rank: when its last band was done (0 for none)
  std::string limit;           // what bounds the run; see Limit()
};

// Replays one run. Throws UsageError on an impossible configuration.
Result Simulate(const Profile& profile, const Config& config);

// What keeps `result` from perfect scaling, in a word: "none" (efficiency of the render
// threads at least 80 %), "master" (paper: rank 0 renders nothing), "link" (rank 0's link
// at least 75 % busy), "granularity" (under 4 bands per render thread, or one band at least
// 40 % of the makespan), "latency" (threads waited for work more than they idled at the end)
// or "imbalance".
std::string Limit(const Profile& profile, const Config& config, const Result& result);

}  // namespace rowtrace::sim
