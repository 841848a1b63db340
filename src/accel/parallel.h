// The thread pool (TBB) behind a narrow interface: the rest of rowtrace runs work in
// parallel through these calls and never sees TBB, which stays private to accel/ with
// Embree, the other user of its threads.
#pragma once

#include <functional>
#include <memory>
#include <string>

namespace rowtrace {

// Calls body(lo, hi) on disjoint sub-ranges that cover [begin, end), in parallel; each
// sub-range holds at least `grain` indices (but the last).
void ParallelFor(int begin, int end, int grain, const std::function<void(int lo, int hi)>& body);

// The calling thread's slot in the pool, 0 <= ThreadSlot() < ThreadSlots(): per-thread
// working memory indexed by it is never shared by two threads at once.
int ThreadSlot();
int ThreadSlots();

// Runs lane(0) ... lane(count - 1) at once, each on a thread of its own, and returns when
// all have returned.
void RunLanes(int count, const std::function<void(int lane)>& lane);

// Runs `work` in an arena of `threads` threads (of the pool's default when 0 or less):
// the parallel work it starts, Embree's builders included, uses that many.
void RunWithThreads(int threads, const std::function<void()>& work);

// The most threads the pool runs at once in this process (TBB's ceiling: 256 workers and
// the calling thread on a small host). A ThreadLimit above it gets no more.
int PoolThreadCeiling();

// Caps the pool at `threads` for as long as it lives.
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  ~ThreadLimit();
  ThreadLimit(const ThreadLimit&) = delete;
  ThreadLimit& operator=(const ThreadLimit&) = delete;
  // How many threads the pool may use now.
  static int Active();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Sets flush-to-zero and denormals-are-zero in this thread and in every pool thread that
// runs work, for as long as the guard lives (Embree asks for both).
class FloatModeGuard {
 public:
  FloatModeGuard();
  ~FloatModeGuard();
  FloatModeGuard(const FloatModeGuard&) = delete;
  FloatModeGuard& operator=(const FloatModeGuard&) = delete;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// For `rowtrace info`: the pool library's version and its default thread count.
std::string ThreadPoolVersion();
int ThreadPoolDefaultThreads();

}  // namespace rowtrace
