#include "cluster/mpi_link.h"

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
