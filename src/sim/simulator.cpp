// The event loop. Time is in seconds from the render's start (the barrier before the work
// is handed out, where the MPI code starts MPI_Wtime). What the model keeps of the MPI code:
//
// - paper: rank 0 sends each worker its block (PaperBlock) one blocking send after the
//   other and renders nothing; each worker renders its block and sends its finished bands
//   by a blocking send, so a message above the channel's eager limit waits for rank 0's
//   main loop to take it before the next one goes.
// - interleaved: position i belongs to rank i mod N (InterleavedOwns); rank 0 renders its
//   own and receives the others' rows.
// - dynamic: every rank starts with an empty queue; rank 0 takes DynamicChunk for itself
//   whenever its queue holds RequestAheadThreshold bands or fewer, a worker sends a request
//   then and rank 0 answers with the next DynamicChunk (an empty one ends the worker's work).
//
// A finished band wakes its rank's main loop, which sends all the bands it finds in one
// message, each weighing what the profile measured; messages from other ranks are
// noticed `poll` (rank 0) or `worker_poll` later, as the loops look for them. Under
// dynamic, rank 0 sends every worker its first chunk unasked.
// A rank's threads take bands from its queue in order. Threads on one node share its cores
// evenly (processor sharing), so a node running more threads than it has cores slows them
// all down. A message uses the sender's and the receiver's end of the link one at a time
// (each end is a serial resource) and overlaps the two ends (cut-through).
#include <algorithm>
#include <cmath>
#include <deque>
#include <queue>
#include <stdexcept>

#include "cluster/band_wire.h"
#include "cluster/schedule.h"
#include "core/error.h"
#include "sim/sim.h"

namespace rowtrace::sim {
namespace {

constexpr int kSpanBytes = 8;  // a chunk: begin and end

enum class EventKind { kNodeDone, kReachesReceiver, kDelivered, kFlush };
enum class MessageKind { kJob, kRequest, kChunk, kBands };

struct Event {
  double t;
  uint64_t seq;  // ties go in the order the events were made
  EventKind kind;
  int index;         // node (kNodeDone) or message
  uint64_t version;  // kNodeDone: valid while the node's version is unchanged
};
struct Later {
  bool operator()(const Event& a, const Event& b) const {
    return a.t > b.t || (a.t == b.t && a.seq > b.seq);
  }
};

struct Message {
  MessageKind kind;
  int src = 0, dst = 0;
  double bytes = 0;
  double sender_done = 0;  // when the sender's end had sent it all
  bool local = false;
  bool blocking = false;   // the sender waits until it is delivered
  int begin = 0, end = 0;  // job and chunk spans
  int rows = 0;            // bands: rows they hold
};

struct Lane {
  bool busy = false;
  double started = 0;
  double idle_since = 0;
};

struct Rank {
  int node = 0;
  int threads = 1;
  bool renders = true;
  std::deque<int> queue;  // bands not yet started
  bool closed = false;    // no more bands will come
  bool asked = false;     // a request is in flight (dynamic)
  std::vector<Lane> lanes;
  double finish = 0;
  double recv_free = 0;  // shared-memory receive end
  double recv_busy = 0;
  double pending_bytes = 0;  // finished bands the main loop has not sent yet
  int pending_rows = 0;
  bool flush_due = false;  // the main loop will take them
  bool sending = false;    // in a blocking rendezvous send (paper)
};

struct Running {
  double target;  // the node's work clock when this band is done
  int rank, lane, band;
  bool operator>(const Running& o) const { return target > o.target; }
};

struct Node {
  int cores = 1;
  int active = 0;     // threads rendering now
  double work = 0;    // seconds of one core's work each active thread has had
  double t_last = 0;  // time `work` was last brought up to date
  uint64_t version = 0;
  std::priority_queue<Running, std::vector<Running>, std::greater<Running>> running;
  double out_free = 0, in_free = 0;  // network link ends
  double in_busy = 0;
  int threads = 0;  // render threads placed on it
  double rate() const { return active <= cores ? 1.0 : static_cast<double>(cores) / active; }
};

class Simulation {
 public:
  Simulation(const Profile& profile, const Config& config) : p_(profile), c_(config) {}

  Result Run() {
    Setup();
    while (!events_.empty()) {
      const Event e = events_.top();
      events_.pop();
      now_ = e.t;
      switch (e.kind) {
        case EventKind::kNodeDone:
          NodeDone(e.index, e.version);
          break;
        case EventKind::kReachesReceiver:
          ReachesReceiver(e.index);
          break;
        case EventKind::kDelivered:
          Delivered(e.index);
          break;
        case EventKind::kFlush:
          Flush(e.index);
          break;
      }
    }
    if (rows_got_ != p_.Rows()) throw std::logic_error("simulation ended with rows missing");
    return Finish();
  }

 private:
  void Setup() {
    const int n = c_.ranks;
    if (n < 1) throw UsageError("a simulated job needs at least one rank");
    if (c_.threads < 1) throw UsageError("a simulated rank needs at least one thread");
    if (c_.ranks_per_node < 1) throw UsageError("a simulated node needs at least one rank");
    if (c_.cores_per_node < 1) throw UsageError("a simulated node needs at least one core");
    if (c_.width < 1) throw UsageError("the simulated image's row width is unknown");
    if (c_.network.bandwidth <= 0 || c_.local.bandwidth <= 0)
      throw UsageError("bandwidth must be positive");
    count_ = static_cast<int>(p_.seconds.size());
    if (!c_.raw_bands && !p_.bytes.empty() && p_.bytes.size() != p_.seconds.size())
      throw UsageError("the profile's bytes column does not cover every band");
    nodes_.resize((n + c_.ranks_per_node - 1) / c_.ranks_per_node);
    for (Node& node : nodes_) node.cores = c_.cores_per_node;
    ranks_.resize(n);
    const bool root_renders = n == 1 || c_.schedule != Schedule::kPaper;
    for (int r = 0; r < n; ++r) {
      Rank& rank = ranks_[r];
      rank.node = r / c_.ranks_per_node;
      rank.threads = c_.threads;
      rank.renders = r > 0 || root_renders;
      if (rank.renders) {
        rank.lanes.resize(rank.threads);
        total_threads_ += rank.threads;
        nodes_[rank.node].threads += rank.threads;
      }
    }
    const bool gather_only = c_.schedule == Schedule::kPaper && n > 1;
    root_poll_ =
        c_.poll >= 0 ? c_.poll : 0.5e-6 * (gather_only ? kGatherOnlyPollUs : RootPollUs(n - 1));
    worker_poll_ = c_.worker_poll >= 0 ? c_.worker_poll : 0.5e-6 * kWorkerWaitingPollUs;
    if (c_.schedule == Schedule::kPaper && n > 1) {
      double t = 0;  // blocking sends, one after the other
      for (int w = 1; w < n; ++w) {
        const Span s = PaperBlock(w - 1, n - 1, count_);
        t = Send(MessageKind::kJob, 0, w, c_.job_bytes, t, s.begin, s.end);
      }
      ranks_[0].closed = true;
    } else if (c_.schedule != Schedule::kDynamic) {
      for (int r = 0; r < n; ++r) {
        for (int i = 0; i < count_; ++i)
          if (InterleavedOwns(i, r, n)) ranks_[r].queue.push_back(i);
        ranks_[r].closed = true;
      }
    } else {
      for (int w = 1; w < n; ++w) {
        const int chunk = DynamicChunk(count_ - next_, ranks_[w].threads, total_threads_);
        Send(MessageKind::kChunk, 0, w, kSpanBytes, 0, next_, next_ + chunk);
        ranks_[w].asked = true;
        next_ += chunk;
        if (chunk > 0) ++chunks_;
      }
    }
    for (int r = 0; r < n; ++r)
      if (ranks_[r].renders) TryStart(r);
  }

  void Push(double t, EventKind kind, int index, uint64_t version = 0) {
    events_.push(Event{t, seq_++, kind, index, version});
  }

  // Sends at `t`; returns when the sender's end is done with it (a blocking send returns).
  double Send(MessageKind kind, int src, int dst, double bytes, double t, int begin = 0,
              int end = 0) {
    Message m;
    m.kind = kind;
    m.src = src;
    m.dst = dst;
    m.bytes = bytes;
    m.begin = begin;
    m.end = end;
    m.local = ranks_[src].node == ranks_[dst].node;
    ++messages_;
    bytes_ += static_cast<uint64_t>(bytes);
    double reaches;
    if (m.local) {
      m.sender_done = t;
      reaches = t + c_.local.latency;
    } else {
      Node& from = nodes_[ranks_[src].node];
      const double start = std::max(t, from.out_free);
      from.out_free = start + c_.network.per_message + bytes / c_.network.bandwidth;
      m.sender_done = from.out_free;
      reaches = start + c_.network.latency;
    }
    messages_list_.push_back(m);
    Push(reaches, EventKind::kReachesReceiver, static_cast<int>(messages_list_.size()) - 1);
    return m.sender_done;
  }

  void ReachesReceiver(int index) {
    const Message& m = messages_list_[index];
    double done;
    if (m.local) {
      Rank& to = ranks_[m.dst];
      const double occupied = c_.local.per_message + m.bytes / c_.local.bandwidth;
      to.recv_free = std::max(now_, to.recv_free) + occupied;
      to.recv_busy += occupied;
      done = to.recv_free;
    } else {
      Node& to = nodes_[ranks_[m.dst].node];
      const double occupied = c_.network.per_message + m.bytes / c_.network.bandwidth;
      to.in_free = std::max(now_, to.in_free) + occupied;
      to.in_busy += occupied;
      done = std::max(to.in_free, m.sender_done + c_.network.latency);
    }
    // A worker waits for its job inside MPI_Probe, so nothing delays it.
    const double noticed =
        m.dst == 0 ? root_poll_ : (m.kind == MessageKind::kJob ? 0 : worker_poll_);
    Push(done + noticed, EventKind::kDelivered, index);
  }

  void Delivered(int index) {
    const Message m = messages_list_[index];
    Rank& to = ranks_[m.dst];
    switch (m.kind) {
      case MessageKind::kJob:
        for (int i = m.begin; i < m.end; ++i) to.queue.push_back(i);
        to.closed = true;
        TryStart(m.dst);
        break;
      case MessageKind::kRequest: {
        const int n = DynamicChunk(count_ - next_, ranks_[m.src].threads, total_threads_);
        Send(MessageKind::kChunk, 0, m.src, kSpanBytes, now_, next_, next_ + n);
        next_ += n;
        if (n > 0) ++chunks_;
        break;
      }
      case MessageKind::kChunk:
        to.asked = false;
        if (m.begin == m.end) to.closed = true;
        for (int i = m.begin; i < m.end; ++i) to.queue.push_back(i);
        TryStart(m.dst);
        break;
      case MessageKind::kBands:
        rows_got_ += m.rows;
        last_row_ = std::max(last_row_, now_);
        if (m.blocking) {
          ranks_[m.src].sending = false;
          Flush(m.src);  // its main thread waited in MPI_Send, and takes what finished meanwhile
        }
        break;
    }
  }

  // Rank 0's own chunks, taken as its main loop does.
  void RefillRoot() {
    Rank& root = ranks_[0];
    while (!root.closed &&
           root.queue.size() <= static_cast<size_t>(RequestAheadThreshold(root.threads))) {
      const int n = DynamicChunk(count_ - next_, root.threads, total_threads_);
      if (n == 0) {
        root.closed = true;
        break;
      }
      for (int i = next_; i < next_ + n; ++i) root.queue.push_back(i);
      next_ += n;
      ++chunks_;
    }
  }

  void TryStart(int r) {
    Rank& rank = ranks_[r];
    const bool dynamic = c_.schedule == Schedule::kDynamic;
    if (dynamic && r == 0) RefillRoot();
    for (int lane = 0; lane < static_cast<int>(rank.lanes.size()) && !rank.queue.empty(); ++lane) {
      if (rank.lanes[lane].busy) continue;
      const int band = rank.queue.front();
      rank.queue.pop_front();
      StartBand(r, lane, band);
      if (dynamic && r == 0) RefillRoot();
    }
    if (dynamic && r > 0 && !rank.closed && !rank.asked &&
        rank.queue.size() <= static_cast<size_t>(RequestAheadThreshold(rank.threads))) {
      rank.asked = true;
      Send(MessageKind::kRequest, r, 0, 0, now_);
    }
  }

  void Advance(Node& node) {
    node.work += (now_ - node.t_last) * node.rate();
    node.t_last = now_;
  }

  void Reschedule(int index) {
    Node& node = nodes_[index];
    ++node.version;
    if (node.running.empty()) return;
    const double dt = std::max(0.0, node.running.top().target - node.work) / node.rate();
    Push(now_ + dt, EventKind::kNodeDone, index, node.version);
  }

  void StartBand(int r, int lane, int band) {
    Rank& rank = ranks_[r];
    Lane& l = rank.lanes[lane];
    wait_ += now_ - l.idle_since;
    l.busy = true;
    l.started = now_;
    Node& node = nodes_[rank.node];
    Advance(node);
    ++node.active;
    node.running.push(Running{node.work + p_.seconds[band] * c_.cost_scale, r, lane, band});
    Reschedule(rank.node);
  }

  void NodeDone(int index, uint64_t version) {
    Node& node = nodes_[index];
    if (version != node.version) return;
    Advance(node);
    node.work = std::max(node.work, node.running.top().target);  // rounding in Advance
    std::vector<Running> done;
    while (!node.running.empty() && node.running.top().target <= node.work) {
      done.push_back(node.running.top());
      node.running.pop();
      --node.active;
    }
    Reschedule(index);
    for (const Running& d : done) FinishBand(d.rank, d.lane, d.band);
  }

  void FinishBand(int r, int lane, int band) {
    Rank& rank = ranks_[r];
    Lane& l = rank.lanes[lane];
    l.busy = false;
    busy_ += now_ - l.started;
    l.idle_since = now_;
    rank.finish = now_;
    const int rows = p_.rows[band];
    if (r == 0) {
      rows_got_ += rows;
      last_row_ = std::max(last_row_, now_);
    } else {
      rank.pending_bytes += BandBytes(band);
      rank.pending_rows += rows;
      if (!rank.flush_due && !rank.sending) {
        rank.flush_due = true;
        Push(now_, EventKind::kFlush, r);
      }
    }
    TryStart(r);
  }

  double BandBytes(int band) const {
    if (!c_.raw_bands && !p_.bytes.empty()) return p_.bytes[band];
    return static_cast<double>(RawBandBytes(c_.width, p_.rows[band], c_.origins));
  }

  // The worker's main loop sends every finished band in one message; under paper by a
  // blocking send, which above the eager limit returns only once rank 0 has taken it.
  void Flush(int r) {
    Rank& rank = ranks_[r];
    rank.flush_due = false;
    if (rank.sending || rank.pending_rows == 0) return;
    const bool blocking =
        c_.schedule == Schedule::kPaper && rank.pending_bytes > Channel(r, 0).eager_limit;
    Send(MessageKind::kBands, r, 0, rank.pending_bytes, now_);
    messages_list_.back().rows = rank.pending_rows;
    messages_list_.back().blocking = blocking;
    rank.sending = blocking;
    rank.pending_bytes = 0;
    rank.pending_rows = 0;
  }

  const Network& Channel(int a, int b) const {
    return ranks_[a].node == ranks_[b].node ? c_.local : c_.network;
  }

  Result Finish() {
    Result res;
    res.seconds = last_row_;
    res.serial_seconds = p_.Total() * c_.cost_scale;
    res.speedup = res.seconds > 0 ? res.serial_seconds / res.seconds : 0;
    res.efficiency = res.speedup / (static_cast<double>(c_.ranks) * c_.threads);
    res.nodes = static_cast<int>(nodes_.size());
    res.render_threads = total_threads_;
    for (const Node& node : nodes_)
      res.oversubscribed = res.oversubscribed || node.threads > node.cores;
    const double in = nodes_.size() > 1 ? nodes_[0].in_busy : 0;
    const double busiest = std::max(in, ranks_[0].recv_busy);
    res.link_utilisation = res.seconds > 0 ? busiest / res.seconds : 0;
    res.busy_seconds = busy_;
    res.wait_seconds = wait_;
    for (const Rank& rank : ranks_) {
      for (const Lane& l : rank.lanes)
        res.tail_seconds += std::max(0.0, res.seconds - l.idle_since);
      res.finish.push_back(rank.finish);
    }
    res.messages = messages_;
    res.bytes = bytes_;
    res.chunks = chunks_;
    res.limit = Limit(p_, c_, res);
    return res;
  }

  const Profile& p_;
  const Config& c_;
  std::priority_queue<Event, std::vector<Event>, Later> events_;
  uint64_t seq_ = 0;
  double now_ = 0;
  std::vector<Node> nodes_;
  std::vector<Rank> ranks_;
  std::vector<Message> messages_list_;
  int count_ = 0;
  int next_ = 0;  // first position not yet handed out (dynamic)
  int total_threads_ = 0;
  int rows_got_ = 0;
  double root_poll_ = 0, worker_poll_ = 0;
  double last_row_ = 0;
  double busy_ = 0, wait_ = 0;
  uint64_t messages_ = 0, bytes_ = 0;
  int chunks_ = 0;
};

}  // namespace

Result Simulate(const Profile& profile, const Config& config) {
  if (profile.seconds.empty()) throw UsageError("the profile has no bands");
  return Simulation(profile, config).Run();
}

std::string Limit(const Profile& profile, const Config& config, const Result& result) {
  // Cores the render threads can use at once.
  int usable = 0;
  const int nodes = result.nodes;
  for (int node = 0; node < nodes; ++node) {
    int threads = 0;
    for (int r = node * config.ranks_per_node;
         r < std::min(config.ranks, (node + 1) * config.ranks_per_node); ++r)
      if (r > 0 || config.ranks == 1 || config.schedule != Schedule::kPaper)
        threads += config.threads;
    usable += std::min(threads, config.cores_per_node);
  }
  const double render_efficiency =
      result.seconds > 0 && usable > 0 ? result.serial_seconds / (result.seconds * usable) : 0;
  if (render_efficiency >= 0.8)
    return config.schedule == Schedule::kPaper && config.ranks > 1 && result.efficiency < 0.8
               ? "master"
               : "none";
  if (result.link_utilisation >= 0.75) return "link";
  double largest = 0;
  for (double s : profile.seconds) largest = std::max(largest, s * config.cost_scale);
  if (profile.seconds.size() < 4.0 * result.render_threads || largest >= 0.4 * result.seconds)
    return "granularity";
  if (result.wait_seconds > result.tail_seconds) return "latency";
  return "imbalance";
}

}  // namespace rowtrace::sim
