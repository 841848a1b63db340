#include "cluster/wire.h"

#include <cstring>
#include <type_traits>

#include "core/error.h"

namespace rowtrace {
namespace {

static_assert(sizeof(RGB) == 3 * sizeof(float), "colours travel as three packed floats");

class Writer {
 public:
  template <typename T>
  void Put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void PutString(const std::string& s) {
    Put(static_cast<uint32_t>(s.size()));
    out_ += s;
  }
  std::string Take() { return std::move(out_); }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(const std::string& bytes, const char* what) : bytes_(bytes), what_(what) {}
  template <typename T>
  T Get() {
    T v;
    Need(sizeof v);
    std::memcpy(&v, bytes_.data() + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  std::string GetString() {
    const uint32_t n = Get<uint32_t>();
    Need(n);
    std::string s = bytes_.substr(at_, n);
    at_ += n;
    return s;
  }
  void End() const {
    if (at_ != bytes_.size()) Fail();
  }

 private:
  void Need(size_t n) const {
    if (bytes_.size() - at_ < n) Fail();
  }
  [[noreturn]] void Fail() const {
    throw RuntimeFailure(std::string("malformed ") + what_ + " message (" + std::to_string(bytes_.size()) + " bytes)");
  }
  const std::string& bytes_;
  const char* what_;
  size_t at_ = 0;
};

}  // namespace

std::string EncodeJobBlock(const JobBlock& job) {
  Writer w;
  w.Put(job.begin);
  w.Put(job.end);
  w.Put(job.first_row);
  w.Put(job.last_row);
  w.Put(job.width);
  w.Put(job.height);
  w.Put(job.scene_hash);
  w.PutString(job.settings);
  return w.Take();
}

JobBlock DecodeJobBlock(const std::string& bytes) {
  Reader r(bytes, "job block");
  JobBlock job;
  job.begin = r.Get<int32_t>();
  job.end = r.Get<int32_t>();
  job.first_row = r.Get<int32_t>();
  job.last_row = r.Get<int32_t>();
  job.width = r.Get<int32_t>();
  job.height = r.Get<int32_t>();
  job.scene_hash = r.Get<uint64_t>();
  job.settings = r.GetString();
  r.End();
  return job;
}

std::string EncodeSpan(int begin, int end) {
  Writer w;
  w.Put(static_cast<int32_t>(begin));
  w.Put(static_cast<int32_t>(end));
  return w.Take();
}

void DecodeSpan(const std::string& bytes, int* begin, int* end) {
  Reader r(bytes, "chunk");
  *begin = r.Get<int32_t>();
  *end = r.Get<int32_t>();
  r.End();
  if (*end < *begin) throw RuntimeFailure("malformed chunk message (end before begin)");
}

size_t RowMessageBytes(int width, bool origins) {
  return kRowHeaderBytes + static_cast<size_t>(width) * (sizeof(RGB) + (origins ? 1 : 0));
}

void EncodeRow(const RowHeader& h, const RGB* colors, const PixelOrigin* origins, int width, char* out) {
  RowHeader header = h;
  if (origins) header.flags |= kRowHasOrigins;
  else header.flags &= ~kRowHasOrigins;
  std::memcpy(out, &header.row, 4);
  std::memcpy(out + 4, &header.flags, 4);
  std::memcpy(out + 8, &header.rays, 8);
  std::memcpy(out + 16, &header.band_seconds, 8);
  std::memcpy(out + kRowHeaderBytes, colors, static_cast<size_t>(width) * sizeof(RGB));
  if (origins)
    std::memcpy(out + kRowHeaderBytes + static_cast<size_t>(width) * sizeof(RGB), origins, static_cast<size_t>(width));
}

RowHeader DecodeRow(const char* bytes, size_t size, int width, RGB* colors, PixelOrigin* origins) {
  RowHeader h;
  if (size < kRowHeaderBytes) throw RuntimeFailure("malformed row message (" + std::to_string(size) + " bytes)");
  std::memcpy(&h.row, bytes, 4);
  std::memcpy(&h.flags, bytes + 4, 4);
  std::memcpy(&h.rays, bytes + 8, 8);
  std::memcpy(&h.band_seconds, bytes + 16, 8);
  const bool has_origins = (h.flags & kRowHasOrigins) != 0;
  if (size != RowMessageBytes(width, has_origins))
    throw RuntimeFailure("malformed row message (" + std::to_string(size) + " bytes for a row " +
                         std::to_string(width) + " pixels wide)");
  std::memcpy(colors, bytes + kRowHeaderBytes, static_cast<size_t>(width) * sizeof(RGB));
  if (has_origins && origins)
    std::memcpy(origins, bytes + kRowHeaderBytes + static_cast<size_t>(width) * sizeof(RGB), static_cast<size_t>(width));
  return h;
}

namespace {

// The report's fields in wire order, written once for both directions.
template <class Report, class Visit>
void VisitReport(Report& report, Visit visit) {
  static_assert(sizeof(BandStats) == 6 * sizeof(uint64_t), "every BandStats field must travel in the report");
  visit(report.rows);
  visit(report.stats.rays.primary);
  visit(report.stats.rays.shadow);
  visit(report.stats.rays.secondary);
  visit(report.stats.traced_pixels);
  visit(report.stats.interpolated_pixels);
  visit(report.stats.probe_rays);
  visit(report.busy_seconds);
  visit(report.messages);
  visit(report.bytes_sent);
}

}  // namespace

std::string EncodeReport(const RankReport& report) {
  Writer w;
  VisitReport(report, [&w](const auto& field) { w.Put(field); });
  return w.Take();
}

RankReport DecodeReport(const std::string& bytes) {
  Reader r(bytes, "report");
  RankReport report;
  VisitReport(report, [&r](auto& field) { field = r.Get<std::remove_reference_t<decltype(field)>>(); });
  r.End();
  return report;
}

}  // namespace rowtrace
