#include "core/progress.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

namespace rowtrace {

double WallSeconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

namespace {

std::string FormatDuration(double seconds) {
  char buf[32];
  if (seconds < 60) {
    std::snprintf(buf, sizeof buf, "%.1fs", seconds);
  } else {
    const long s = static_cast<long>(seconds);
    std::snprintf(buf, sizeof buf, "%ldm%02lds", s / 60, s % 60);
  }
  return buf;
}

}  // namespace

Progress::Progress(std::string title, int64_t total_rows, bool enabled)
    : title_(std::move(title)),
      total_(total_rows),
      enabled_(enabled),
      terminal_(::isatty(STDERR_FILENO) == 1),
      start_(WallSeconds()) {
  if (enabled_) thread_ = std::thread([this] { Run(); });
}

Progress::~Progress() { Finish(); }

std::string Progress::Format(const std::string& title, int64_t done, int64_t total, uint64_t rays,
                             double elapsed, int bar_width) {
  const double fraction = total > 0 ? static_cast<double>(done) / static_cast<double>(total) : 1.0;
  std::string line = title + " ";
  if (bar_width > 0) {
    const int filled = static_cast<int>(fraction * bar_width + 0.5);
    line += '[';
    line.append(static_cast<size_t>(filled), '#');
    line.append(static_cast<size_t>(bar_width - filled), ' ');
    line += "] ";
  }
  char buf[160];
  const double rate = elapsed > 0 ? static_cast<double>(rays) / elapsed : 0.0;
  std::snprintf(buf, sizeof buf, "%lld/%lld rows, %.2f Mrays/s, %s elapsed",
                static_cast<long long>(done), static_cast<long long>(total), rate / 1e6,
                FormatDuration(elapsed).c_str());
  line += buf;
  if (done > 0 && done < total) {
    const double eta = elapsed * (1.0 - fraction) / fraction;
    line += ", ETA " + FormatDuration(eta);
  }
  return line;
}

void Progress::Draw(bool final_line) {
  const double elapsed = WallSeconds() - start_;
  const std::string line =
      Format(title_, rows_done_.load(), total_, rays_done_.load(), elapsed, terminal_ ? 30 : 0);
  if (terminal_) {
    std::fprintf(stderr, "\r\033[K%s%s", line.c_str(), final_line ? "\n" : "");
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
}

void Progress::Run() {
  // On a terminal the bar moves several times a second; in a log, one line every 5 s.
  const auto period = terminal_ ? std::chrono::milliseconds(200) : std::chrono::milliseconds(5000);
  std::unique_lock<std::mutex> lock(mutex_);
  bool drew = false;
  while (!wake_.wait_for(lock, period, [this] { return stop_; })) {
    Draw(false);
    drew = true;
  }
  // Short renders leave no trace in logs; on a terminal the bar is completed.
  if (terminal_ || drew) Draw(true);
}

void Progress::Finish() {
  if (!enabled_ || finished_) return;
  finished_ = true;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

namespace {
std::atomic<LoadProgress*> active_load{nullptr};
constexpr double kLoadQuietSeconds = 1.0;  // loads shorter than this show nothing
}  // namespace

LoadProgress::LoadProgress(bool enabled)
    : enabled_(enabled), terminal_(::isatty(STDERR_FILENO) == 1) {
  active_load.store(this);
  if (enabled_) thread_ = std::thread([this] { Run(); });
}

LoadProgress::~LoadProgress() {
  active_load.store(nullptr);
  if (!enabled_) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  thread_.join();
  if (drawn_ && terminal_) std::fprintf(stderr, "\n");
}

LoadProgress* LoadProgress::Active() { return active_load.load(); }

std::function<void(size_t)> LoadProgress::Reporter() {
  LoadProgress* p = Active();
  if (!p) return {};
  return [p](size_t bytes) { p->SetDone(bytes); };
}

void LoadProgress::Stage(const std::string& what, uint64_t total_bytes) {
  std::lock_guard<std::mutex> lock(mutex_);
  what_ = what;
  total_ = total_bytes;
  done_.store(0);
  stage_changed_ = true;
}

std::string LoadProgress::Format(const std::string& what, uint64_t done, uint64_t total) {
  if (total == 0) return what;
  done = std::min(done, total);
  char buf[96];
  std::snprintf(buf, sizeof buf, ": %d %% (%.0f of %.0f MB)",
                static_cast<int>(100 * static_cast<double>(done) / static_cast<double>(total)),
                static_cast<double>(done) / 1e6, static_cast<double>(total) / 1e6);
  return what + buf;
}

void LoadProgress::Draw() {
  const std::string line = Format(what_, done_.load(std::memory_order_relaxed), total_);
  if (line.empty()) return;
  if (terminal_) {
    std::fprintf(stderr, "\r\033[K%s", line.c_str());
  } else {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  std::fflush(stderr);
  drawn_ = true;
}

void LoadProgress::Run() {
  const double start = WallSeconds();
  const auto period = std::chrono::milliseconds(terminal_ ? 200 : 1000);
  double last_line = 0;
  std::unique_lock<std::mutex> lock(mutex_);
  while (!wake_.wait_for(lock, period, [this] { return stop_; })) {
    const double now = WallSeconds();
    if (now - start < kLoadQuietSeconds) continue;
    // In a log: a line when the stage changes, and every 5 s within one.
    if (terminal_ || stage_changed_ || now - last_line >= 5) {
      Draw();
      last_line = now;
      stage_changed_ = false;
    }
  }
}

}  // namespace rowtrace
