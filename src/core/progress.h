// Progress of a long render on stderr: a bar redrawn in place on a terminal, a plain line
// every few seconds otherwise. Workers only bump atomic counters; one thread draws.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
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

  // The line the display shows, for tests: "title [####    ] 120/600 rows ...".
  static std::string Format(const std::string& title, int64_t done, int64_t total,
                            uint64_t rays, double elapsed, int bar_width);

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

double WallSeconds();

}  // namespace rowtrace
