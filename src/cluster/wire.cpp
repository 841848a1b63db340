#include "cluster/wire.h"

#include <cstring>
#include <type_traits>

#include "core/error.h"
#include "core/wire_bytes.h"

namespace rowtrace {
namespace {

static_assert(sizeof(RGB) == 3 * sizeof(float), "colours travel as three packed floats");

}  // namespace

std::string EncodeJobBlock(const JobBlock& job) {
  WireWriter w;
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
  WireReader r(bytes, "job block");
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
  WireWriter w;
  w.Put(static_cast<int32_t>(begin));
  w.Put(static_cast<int32_t>(end));
  return w.Take();
}

void DecodeSpan(const std::string& bytes, int* begin, int* end) {
  WireReader r(bytes, "chunk");
  *begin = r.Get<int32_t>();
  *end = r.Get<int32_t>();
  r.End();
  if (*end < *begin) throw RuntimeFailure("malformed chunk message (end before begin)");
}

std::string EncodeFrameSpan(int frame, int begin, int end) {
  WireWriter w;
  w.Put(static_cast<int32_t>(frame));
  w.Put(static_cast<int32_t>(begin));
  w.Put(static_cast<int32_t>(end));
  return w.Take();
}

void DecodeFrameSpan(const std::string& bytes, int* frame, int* begin, int* end) {
  WireReader r(bytes, "frame chunk");
  *frame = r.Get<int32_t>();
  *begin = r.Get<int32_t>();
  *end = r.Get<int32_t>();
  r.End();
  if (*end < *begin || *frame < 0 || *begin < 0)
    throw RuntimeFailure("malformed frame chunk message");
}

std::string FrameBandsHeader(int frame) {
  WireWriter w;
  w.Put(static_cast<int32_t>(frame));
  return w.Take();
}

std::string SplitFrameBands(const std::string& bytes, int* frame) {
  int32_t f = 0;
  if (bytes.size() < sizeof f) throw RuntimeFailure("malformed band message (no frame index)");
  std::memcpy(&f, bytes.data(), sizeof f);
  *frame = f;
  return bytes.substr(sizeof f);
}

namespace {

// The report's fields in wire order, written once for both directions.
template <class Report, class Visit>
void VisitReport(Report& report, Visit visit) {
  static_assert(sizeof(BandStats) == (10 + Renderer::kMaxRounds) * sizeof(uint64_t),
                "every BandStats field must travel in the report");
  visit(report.rows);
  visit(report.stats.rays.primary);
  visit(report.stats.rays.shadow);
  visit(report.stats.rays.light_sample);
  visit(report.stats.rays.occlusion);
  visit(report.stats.rays.secondary);
  visit(report.stats.rays.non_finite);
  visit(report.stats.rays.first_non_finite);
  visit(report.stats.traced_pixels);
  visit(report.stats.interpolated_pixels);
  visit(report.stats.probe_rays);
  for (auto& count : report.stats.pixels_by_round) visit(count);
  visit(report.busy_seconds);
  visit(report.messages);
  visit(report.bytes_sent);
}

}  // namespace

std::string EncodeReport(const RankReport& report) {
  WireWriter w;
  VisitReport(report, [&w](const auto& field) { w.Put(field); });
  return w.Take();
}

RankReport DecodeReport(const std::string& bytes) {
  WireReader r(bytes, "report");
  RankReport report;
  VisitReport(report,
              [&r](auto& field) { field = r.Get<std::remove_reference_t<decltype(field)>>(); });
  r.End();
  return report;
}

}  // namespace rowtrace
