// Files that must not outlive a run ended by SIGINT, SIGTERM or SIGHUP (Ctrl-C, a Slurm
// cancel or time limit): a temporary file being written, a video being encoded. The
// handler removes them and ends the process by the same signal, so that its status says
// what ended it.
#pragma once

#include <string>

namespace rowtrace {

// Installs the handler; once, before any file is written.
void InstallInterruptCleanup();

// While it lives, `path` is removed if one of those signals ends the process. A path
// longer than the handler can hold is not guarded.
class RemovedIfInterrupted {
 public:
  explicit RemovedIfInterrupted(const std::string& path);
  ~RemovedIfInterrupted();
  RemovedIfInterrupted(const RemovedIfInterrupted&) = delete;
  RemovedIfInterrupted& operator=(const RemovedIfInterrupted&) = delete;

 private:
  int slot_;
};

}  // namespace rowtrace
