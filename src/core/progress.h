// Progress of a long render on stderr: a bar redrawn in place on a terminal, a plain line
// every few seconds otherwise. Workers only bump atomic counters; one thread draws.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <string>
#include <thread>

namespace rowtrace {

class Progress {
 public:
  // `enabled` false draws nothing (--quiet, or a rank other than 0).
  Progress(std::string title, int64_t total_rows, bool enabled);
  ~Progress();
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void Add(int64_t rows, uint64_t rays) {
    rows_done_.fetch_add(rows, std::memory_order_relaxed);
    rays_done_.fetch_add(rays, std::memory_order_relaxed);
  }
  // Draws the final state and stops the drawing thread.
  void Finish();
  // A new title for the lines still to come ("frame 3/240").
  void SetTitle(std::string title) {
    std::lock_guard<std::mutex> lock(mutex_);
    title_ = std::move(title);
  }

  // The line the display shows, for tests: "title [####    ] 120/600 rows ...".
  static std::string Format(const std::string& title, int64_t done, int64_t total, uint64_t rays,
                            double elapsed, int bar_width);

 private:
  void Run();
  void Draw(bool final_line);

  std::string title_;
  int64_t total_;
  bool enabled_;
  bool terminal_;
  std::atomic<int64_t> rows_done_{0};
  std::atomic<uint64_t> rays_done_{0};
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  bool finished_ = false;
  std::thread thread_;
  double start_;
};

// What a long scene load is doing, on stderr once it has taken a second: a line such as
// "loading big.obj: 61 % (69 of 113 MB)", then "building the BVH of 3000000 triangles";
// redrawn in place on a terminal, a line per stage (and every 5 s) otherwise. Loaders find
// the one in effect through Active(), so that they need no parameter for it.
class LoadProgress {
 public:
  explicit LoadProgress(bool enabled);  // in effect until destroyed
  ~LoadProgress();
  LoadProgress(const LoadProgress&) = delete;
  LoadProgress& operator=(const LoadProgress&) = delete;

  // A new stage; with `total_bytes` > 0 the line shows how many of them are done.
  void Stage(const std::string& what, uint64_t total_bytes = 0);
  void SetDone(uint64_t bytes) { done_.store(bytes, std::memory_order_relaxed); }

  static LoadProgress* Active();
  // A callback setting the active display's done bytes (from any thread), or an empty one.
  static std::function<void(size_t)> Reporter();
  // "what: 61 % (69 of 113 MB)", or `what` alone when `total` is 0.
  static std::string Format(const std::string& what, uint64_t done, uint64_t total);

 private:
  void Run();
  void Draw();

  bool enabled_;
  bool terminal_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  bool drawn_ = false;
  bool stage_changed_ = false;
  std::string what_;
  uint64_t total_ = 0;
  std::atomic<uint64_t> done_{0};
  std::thread thread_;
};

double WallSeconds();

}  // namespace rowtrace
