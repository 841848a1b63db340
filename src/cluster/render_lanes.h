// Render lanes: the threads of one rank that render bands from a queue while its main
// thread talks MPI. No MPI here: the lanes only hand finished bands to the main thread.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "accel/parallel.h"
#include "cluster/band_wire.h"
#include "core/frame_pixels.h"
#include "interp/interpolator.h"

namespace rowtrace {

// Where render lanes put a finished band: a worker encodes it for the wire, the root
// keeps it in its frame.
struct LaneOutput {
  bool encode = false;  // worker
  Wire wire = Wire::kFloat;
  uint8_t keep = 0;                             // root: BandForm bits
  FramePixels* frame = nullptr;                 // root
  std::vector<PixelOrigin>* origins = nullptr;  // root, when the map is gathered
};

// A frame the lanes render bands of, and where its finished bands go. A queue may hold
// bands of several frames (a sequence); each band names its frame.
struct LaneFrame {
  const Interpolator* bands = nullptr;
  LaneOutput output;
  int index = 0;  // the frame's place in its sequence
};

// A band to render; `frame` null means the lanes' own frame.
struct BandUnit {
  int band = 0;
  const LaneFrame* frame = nullptr;
};

// Bands this rank may start, fed by the main thread and drained by the render threads.
class BandQueue {
 public:
  void Add(int band, const LaneFrame* frame = nullptr) {
    {
      std::lock_guard<std::mutex> l(m_);
      bands_.push_back(BandUnit{band, frame});
    }
    cv_.notify_one();
  }
  void Close() {
    {
      std::lock_guard<std::mutex> l(m_);
      closed_ = true;
    }
    cv_.notify_all();
  }
  void Stop() {
    {
      std::lock_guard<std::mutex> l(m_);
      stopped_ = true;
    }
    cv_.notify_all();
  }
  size_t Unstarted() {
    std::lock_guard<std::mutex> l(m_);
    return bands_.size();
  }
  bool closed() {
    std::lock_guard<std::mutex> l(m_);
    return closed_;
  }
  // Blocks until there is a band, or none will come.
  bool Pop(BandUnit* band) {
    std::unique_lock<std::mutex> l(m_);
    cv_.wait(l, [&] { return stopped_ || closed_ || !bands_.empty(); });
    if (stopped_ || bands_.empty()) return false;
    *band = bands_.front();
    bands_.pop_front();
    return true;
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<BandUnit> bands_;
  bool closed_ = false;
  bool stopped_ = false;
};

// A band finished by a render thread, handed to the main thread.
struct FinishedBand {
  int band = 0;
  const LaneFrame* frame = nullptr;  // as queued
  uint64_t rays = 0;
  double seconds = 0;
  std::string message;  // the band encoded for the root (workers only)
};

// Runs `threads` render lanes over the queue on the thread pool, off the main thread.
class RenderLanes {
 public:
  RenderLanes(const Interpolator& bands, BandQueue& queue, int threads, LaneOutput output,
              bool need_origins)
      : own_{&bands, output, 0},
        queue_(queue),
        threads_(threads),
        need_origins_(need_origins),
        stats_(threads),
        busy_(threads, 0.0) {}
  // Lanes with no frame of their own: every band queued names its frame.
  RenderLanes(BandQueue& queue, int threads)
      : queue_(queue),
        threads_(threads),
        need_origins_(false),
        stats_(threads),
        busy_(threads, 0.0) {}
  ~RenderLanes() { Join(); }

  void Start() {
    // A rank bound to fewer cores than it has threads still gets them all (TBB would cap
    // its workers at the affinity mask); the root warns about the binding instead.
    limit_ = std::make_unique<ThreadLimit>(threads_);
    driver_ = std::thread([this] {
      RunLanes(threads_, [this](int lane) { RunLane(lane); });
      done_ = true;
      { std::lock_guard<std::mutex> l(m_); }  // a waiter between its check and its wait still wakes
      finished_cv_.notify_all();
    });
  }
  void Join() {
    if (driver_.joinable()) driver_.join();
  }
  bool done() const { return done_; }
  // Returns once a band has finished (or the lanes have), or after `timeout`.
  void WaitForBand(std::chrono::microseconds timeout) { WaitForBands(1, timeout); }
  // The same once `bands` finished bands wait to be taken; the lanes wake the waiter only
  // then, so a main loop that can let bands gather is not woken by each.
  void WaitForBands(size_t bands, std::chrono::microseconds timeout) {
    std::unique_lock<std::mutex> l(m_);
    wanted_ = bands;
    finished_cv_.wait_for(l, timeout,
                          [&] { return finished_.size() >= bands || !failure_.empty() || done_; });
    wanted_ = 1;
  }
  std::deque<FinishedBand> Take() {
    std::lock_guard<std::mutex> l(m_);
    std::deque<FinishedBand> out;
    out.swap(finished_);
    return out;
  }
  bool failed(std::string* message, int* code) {
    std::lock_guard<std::mutex> l(m_);
    if (failure_.empty()) return false;
    *message = failure_;
    *code = failure_code_;
    return true;
  }
  BandStats stats() const {
    BandStats s;
    for (const BandStats& l : stats_) s += l;
    return s;
  }
  double busy_per_thread() const {
    double b = 0;
    for (double l : busy_) b += l;
    return b / threads_;
  }

 private:
  // One lane: renders bands off the queue until it is empty and closed, or stopped.
  void RunLane(int lane);
  void Fail(const std::string& message, int code) {
    {
      std::lock_guard<std::mutex> l(m_);
      if (failure_.empty()) {
        failure_ = message;
        failure_code_ = code;
      }
    }
    queue_.Stop();
    finished_cv_.notify_all();
  }

  const LaneFrame own_;
  BandQueue& queue_;
  const int threads_;
  const bool need_origins_;
  std::vector<BandStats> stats_;
  std::vector<double> busy_;
  std::unique_ptr<ThreadLimit> limit_;
  std::thread driver_;
  std::atomic<bool> done_{false};
  std::mutex m_;
  std::condition_variable finished_cv_;
  std::deque<FinishedBand> finished_;
  size_t wanted_ = 1;  // finished bands the waiting main loop wants before it wakes
  std::string failure_;
  int failure_code_ = 1;
};

}  // namespace rowtrace
