#include "cluster/mpi_link.h"

#include <algorithm>
#include <cstdlib>

#include "core/progress.h"

namespace rowtrace {

double RankTimeout() {
  const char* v = std::getenv("ROWTRACE_RANK_TIMEOUT");
  const double s = v ? std::atof(v) : 0;
  return s > 0 ? s : 10.0;
}

void Outgoing::Send(std::string bytes, int dest, int tag) {
  pending_.emplace_back();
  Pending& p = pending_.back();
  p.bytes = std::move(bytes);
  MPI_Isend(p.bytes.data(), static_cast<int>(p.bytes.size()), MPI_BYTE, dest, tag, MPI_COMM_WORLD,
            &p.request);
  Count(p.bytes.size());
}

void Outgoing::Count(size_t bytes) {
  ++messages;
  bytes_sent += bytes;
  last_send = WallSeconds();
}

void Outgoing::Poll() {
  for (auto it = pending_.begin(); it != pending_.end();) {
    int flag = 0;
    MPI_Test(&it->request, &flag, MPI_STATUS_IGNORE);
    it = flag ? pending_.erase(it) : std::next(it);
  }
}

Incoming::Incoming(int ranks)
    : heard_(ranks, WallSeconds()), oldest_arriving_(ranks, 0), blocked_(ranks, 0) {}

void Incoming::Poll() {
  const double now = WallSeconds();
  for (int matched = 0; matched < 256; ++matched) {
    int flag = 0;
    MPI_Message message;
    MPI_Status status;
    MPI_Improbe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &message, &status);
    if (!flag) break;
    int n = 0;
    MPI_Get_count(&status, MPI_BYTE, &n);
    arriving_.emplace_back();
    Arriving& a = arriving_.back();
    a.source = status.MPI_SOURCE;
    a.tag = status.MPI_TAG;
    a.bytes.resize(static_cast<size_t>(n));
    MPI_Imrecv(a.bytes.data(), n, MPI_BYTE, &message, &a.request);
    heard_[a.source] = now;
  }
  // A sender's data comes in the order its messages were matched: only the oldest one
  // still arriving has to be making headway.
  std::fill(oldest_arriving_.begin(), oldest_arriving_.end(), 0);
  for (Arriving& a : arriving_) {
    if (a.in) continue;
    int flag = 0;
    MPI_Test(&a.request, &flag, MPI_STATUS_IGNORE);
    if (flag) {
      a.in = true;
      heard_[a.source] = now;
    } else if (oldest_arriving_[a.source] == 0) {
      oldest_arriving_[a.source] = a.bytes.size();
    }
  }
}

bool Incoming::Take(int* source, int* tag, std::string* bytes) {
  ++pass_;  // marks the sources met with a message still arriving, in this call only
  for (auto it = arriving_.begin(); it != arriving_.end(); ++it) {
    if (blocked_[it->source] == pass_) continue;
    if (!it->in) {
      blocked_[it->source] = pass_;
      continue;
    }
    *source = it->source;
    *tag = it->tag;
    bytes->swap(it->bytes);
    arriving_.erase(it);
    return true;
  }
  return false;
}

bool Incoming::Silent(int rank, double now, double timeout) const {
  const double allowed =
      timeout + static_cast<double>(oldest_arriving_[rank]) / kSlowestLinkBytesPerSecond;
  return now - heard_[rank] > allowed;
}

bool Receive(int source, int tag, MPI_Status* status, std::string* bytes) {
  int flag = 0;
  MPI_Iprobe(source, tag, MPI_COMM_WORLD, &flag, status);
  if (!flag) return false;
  int n = 0;
  MPI_Get_count(status, MPI_BYTE, &n);
  bytes->resize(static_cast<size_t>(n));
  MPI_Recv(bytes->data(), n, MPI_BYTE, status->MPI_SOURCE, status->MPI_TAG, MPI_COMM_WORLD,
           MPI_STATUS_IGNORE);
  return true;
}

std::string ReceiveBlocking(int source, int tag) {
  MPI_Status status;
  MPI_Probe(source, tag, MPI_COMM_WORLD, &status);
  int n = 0;
  MPI_Get_count(&status, MPI_BYTE, &n);
  std::string bytes(static_cast<size_t>(n), '\0');
  MPI_Recv(bytes.data(), n, MPI_BYTE, source, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return bytes;
}

std::string FailureText(int code, const std::string& message) {
  return std::to_string(code) + " " + message;
}

void ParseFailure(const std::string& text, int* code, std::string* message) {
  const size_t sp = text.find(' ');
  *code = std::atoi(text.substr(0, sp).c_str());
  if (*code == 0) *code = 1;
  *message = sp == std::string::npos ? text : text.substr(sp + 1);
}

}  // namespace rowtrace
