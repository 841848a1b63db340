#include "core/interrupt_cleanup.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstring>

namespace rowtrace {

namespace {

// Fixed slots, so that the handler touches no heap and no lock: a slot is free, being
// filled, or armed; the handler unlinks the armed ones.
constexpr int kSlots = 64;
constexpr size_t kMaxPath = 4096;
enum SlotState : int { kFree = 0, kFilling = 1, kArmed = 2 };
std::atomic<int> slot_state[kSlots];
char slot_path[kSlots][kMaxPath];

constexpr int kSignals[] = {SIGINT, SIGTERM, SIGHUP};

void RemoveAndDie(int sig) {
  for (int i = 0; i < kSlots; ++i)
    if (slot_state[i].load() == kArmed) ::unlink(slot_path[i]);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

}  // namespace

void InstallInterruptCleanup() {
  for (int sig : kSignals) {
    struct sigaction action = {};
    action.sa_handler = RemoveAndDie;
    sigemptyset(&action.sa_mask);
    for (int other : kSignals) sigaddset(&action.sa_mask, other);
    // A signal the process was started to ignore (nohup) stays ignored.
    struct sigaction old = {};
    sigaction(sig, nullptr, &old);
    if (old.sa_handler != SIG_IGN) sigaction(sig, &action, nullptr);
  }
}

RemovedIfInterrupted::RemovedIfInterrupted(const std::string& path) : slot_(-1) {
  if (path.size() >= kMaxPath) return;
  for (int i = 0; i < kSlots; ++i) {
    int expected = kFree;
    if (!slot_state[i].compare_exchange_strong(expected, kFilling)) continue;
    std::memcpy(slot_path[i], path.c_str(), path.size() + 1);
    slot_state[i].store(kArmed);
    slot_ = i;
    return;
  }
}

RemovedIfInterrupted::~RemovedIfInterrupted() {
  if (slot_ >= 0) slot_state[slot_].store(kFree);
}

}  // namespace rowtrace
