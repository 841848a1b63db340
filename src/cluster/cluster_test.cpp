#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "cluster/band_wire.h"
#include "cluster/journal.h"
#include "cluster/launch.h"
#include "cluster/schedule.h"
#include "cluster/wire.h"
#include "core/error.h"

namespace rowtrace {
namespace {

TEST(ClusterLaunch, DetectsMpirunFromEnvironment) {
  std::map<std::string, std::string> env;
  auto get = [&](const char* name) -> const char* {
    auto it = env.find(name);
    return it == env.end() ? nullptr : it->second.c_str();
  };
  EXPECT_FALSE(LaunchedByMpirun(get));
  env["OMPI_COMM_WORLD_SIZE"] = "";
  EXPECT_FALSE(LaunchedByMpirun(get));
  env["OMPI_COMM_WORLD_SIZE"] = "2";
  EXPECT_TRUE(LaunchedByMpirun(get));
  env.clear();
  env["PMIX_RANK"] = "0";
  EXPECT_TRUE(LaunchedByMpirun(get));
}

TEST(ClusterLaunch, RefusesCopiesThatAreNotOneJob) {
  std::map<std::string, std::string> env;
  auto get = [&](const char* name) -> const char* {
    auto it = env.find(name);
    return it == env.end() ? nullptr : it->second.c_str();
  };
  EXPECT_EQ(LaunchProblem(get, 0), "");
  EXPECT_EQ(LaunchedProcesses(get), 1);
  // A bare srun -n 3: no PMI at all.
  env["SLURM_STEP_NUM_TASKS"] = "3";
  EXPECT_EQ(LaunchedProcesses(get), 3);
  EXPECT_NE(LaunchProblem(get, 0).find("srun --mpi=pmix -n 3"), std::string::npos);
  // srun --mpi=pmi2.
  env["PMI_RANK"] = "0";
  env["PMI_SIZE"] = "3";
  EXPECT_NE(LaunchProblem(get, 0).find("PMI-2"), std::string::npos);
  // srun --mpi=pmix: fine before MPI starts, and once MPI sees all three.
  env.erase("PMI_RANK");
  env.erase("PMI_SIZE");
  env["PMIX_RANK"] = "0";
  EXPECT_EQ(LaunchProblem(get, 0), "");
  EXPECT_EQ(LaunchProblem(get, 3), "");
  // ...but not when MPI finds itself alone.
  EXPECT_NE(LaunchProblem(get, 1).find("MPI sees 1"), std::string::npos);
  // srun -n 1, and a single process, are fine.
  env.clear();
  env["SLURM_STEP_NUM_TASKS"] = "1";
  EXPECT_EQ(LaunchProblem(get, 0), "");
  EXPECT_EQ(LaunchProblem(get, 1), "");
}

TEST(ClusterSchedule, PaperBlocksCoverEveryPositionOnce) {
  for (int workers = 1; workers <= 7; ++workers)
    for (int count = 0; count <= 40; ++count) {
      int next = 0;
      for (int w = 0; w < workers; ++w) {
        const Span s = PaperBlock(w, workers, count);
        EXPECT_EQ(s.begin, next);
        EXPECT_GE(s.size(), count / workers);
        EXPECT_LE(s.size(), count / workers + 1);
        next = s.end;
      }
      EXPECT_EQ(next, count);
    }
  EXPECT_EQ(PaperBlock(0, 2, 600).end, 300);
  EXPECT_EQ(PaperBlock(1, 3, 10).begin, 4);  // 4, 3, 3
}

TEST(ClusterSchedule, InterleavedIsTachyonsModulo) {
  EXPECT_TRUE(InterleavedOwns(0, 0, 3));
  EXPECT_TRUE(InterleavedOwns(4, 1, 3));
  EXPECT_FALSE(InterleavedOwns(4, 2, 3));
}

TEST(ClusterSchedule, DynamicChunksShrinkAndCoverTheWork) {
  // Two ranks of one thread on 1200 rows: a third of the fair share first, then less and
  // less.
  EXPECT_EQ(DynamicChunk(1200, 1, 2), 200);
  EXPECT_EQ(DynamicChunk(1000, 1, 2), 167);
  EXPECT_EQ(DynamicChunk(1, 1, 2), 1);
  EXPECT_EQ(DynamicChunk(0, 1, 2), 0);
  // Never less than one band per thread, never more than is left.
  EXPECT_EQ(DynamicChunk(3, 4, 8), 3);
  EXPECT_EQ(DynamicChunk(10, 4, 8), 4);
  // A rank with more threads gets a bigger share.
  EXPECT_GT(DynamicChunk(1000, 4, 6), DynamicChunk(1000, 2, 6));
  int remaining = 1800, chunks = 0, last = 1 << 30;
  while (remaining > 0) {
    const int c = DynamicChunk(remaining, 1, 3);
    ASSERT_GT(c, 0);
    EXPECT_LE(c, last);
    last = c;
    remaining -= c;
    ++chunks;
  }
  EXPECT_EQ(remaining, 0);
  EXPECT_LT(chunks, 60);  // guided: logarithmic in the work, not one message a row
  EXPECT_EQ(RequestAheadThreshold(2), 2);
}

// A frame 7 pixels wide in bands of 2 rows (the last band has 1), with values that test
// exactness: negative zero, a denormal, large and tiny values, and repeats.
struct BandWireFixture {
  static constexpr int kWidth = 7, kHeight = 5, kBandRows = 2;
  std::vector<RGB> pixels;
  std::vector<PixelOrigin> origins;
  BandWireFixture() {
    for (int i = 0; i < kWidth * kHeight; ++i) {
      const float v = static_cast<float>(i) * 0.137f;
      pixels.push_back(i % 5 == 0 ? RGB(-0.0f, 1e-40f, 7e30f) : RGB(v, v * v, 1.0f / (1 + v)));
      origins.push_back(static_cast<PixelOrigin>(i % 3));
    }
  }
  const RGB* Band(int band) const { return pixels.data() + band * kBandRows * kWidth; }
  int RowsIn(int band) const { return std::min(kBandRows, kHeight - band * kBandRows); }
};

TEST(ClusterWire, EveryWireDeliversItsFormExactly) {
  const BandWireFixture fx;
  for (Wire wire : {Wire::kPng, Wire::kRgb8, Wire::kFloat, Wire::kRaw}) {
    SCOPED_TRACE(ToString(wire));
    EXPECT_EQ(ParseWire(ToString(wire)), wire);
    // The root's copy, each band stored from this process, to compare with.
    FramePixels local(fx.kWidth, fx.kHeight, fx.kBandRows);
    local.Allocate(DeliveredForm(wire));
    std::vector<uint8_t> scratch;
    std::string message;
    for (int band = 0; band < 3; ++band) {
      StoreBand(band, DeliveredForm(wire), fx.Band(band), &local, &scratch);
      AppendBand(&message, wire, BandFacts{band, 1000u + band, 0.5 * band, 0}, fx.Band(band),
                 fx.origins.data() + band * fx.kBandRows * fx.kWidth, fx.kWidth, fx.RowsIn(band));
    }
    FramePixels got(fx.kWidth, fx.kHeight, fx.kBandRows);
    got.Allocate(DeliveredForm(wire));
    std::vector<PixelOrigin> origins(fx.pixels.size(), PixelOrigin::kTraced);
    const std::vector<BandFacts> facts = AcceptBands(message, &got, origins.data());
    ASSERT_EQ(facts.size(), 3u);
    uint64_t bytes = 0;
    for (int band = 0; band < 3; ++band) {
      EXPECT_EQ(facts[band].band, band);
      EXPECT_EQ(facts[band].rays, 1000u + band);
      // The band's seconds plus its encoding, which takes well under a second here.
      EXPECT_GE(facts[band].seconds, 0.5 * band);
      EXPECT_LT(facts[band].seconds, 0.5 * band + 1.0);
      EXPECT_EQ(got.forms[band], DeliveredForm(wire));
      bytes += facts[band].bytes;
    }
    EXPECT_EQ(bytes, message.size());
    EXPECT_EQ(origins, fx.origins);
    switch (DeliveredForm(wire)) {
      case kBandLinear:
        EXPECT_EQ(std::memcmp(got.linear.row(0), fx.pixels.data(), fx.pixels.size() * sizeof(RGB)),
                  0);
        break;
      case kBandDisplay:
        EXPECT_EQ(got.display, local.display);
        break;
      case kBandPng:
        for (int band = 0; band < 3; ++band) {
          EXPECT_EQ(got.segments[band].deflated, local.segments[band].deflated);
          EXPECT_EQ(got.segments[band].adler, local.segments[band].adler);
        }
        break;
      default:
        ADD_FAILURE();
    }
    // Cut short, or a band beyond the frame: refused, not read past.
    FramePixels other(fx.kWidth, fx.kHeight, fx.kBandRows);
    other.Allocate(DeliveredForm(wire));
    EXPECT_THROW(AcceptBands(message.substr(0, message.size() - 1), &other, nullptr),
                 RuntimeFailure);
    FramePixels shorter(fx.kWidth, 2, fx.kBandRows);
    shorter.Allocate(DeliveredForm(wire));
    EXPECT_THROW(AcceptBands(message, &shorter, nullptr), RuntimeFailure);
    // A frame set up for another form refuses the band.
    FramePixels unprepared(fx.kWidth, fx.kHeight, fx.kBandRows);
    EXPECT_THROW(AcceptBands(message, &unprepared, nullptr), RuntimeFailure);
  }
  EXPECT_THROW(ParseWire("jpeg"), UsageError);
}

TEST(ClusterWire, CompactWiresAreSmallerThanRawOnSmoothRows) {
  // A smooth gradient, as sky and floor are: the 8-bit forms should need a fraction of a
  // byte a pixel, the lossless float form well under the raw 12.
  const int width = 256, rows = 4;
  std::vector<RGB> px;
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < width; ++x) px.push_back(RGB(0.2f + 0.001f * x, 0.3f, 0.5f + 0.0005f * y));
  auto bytes_per_pixel = [&](Wire wire) {
    std::string m;
    AppendBand(&m, wire, BandFacts{}, px.data(), nullptr, width, rows);
    return static_cast<double>(m.size()) / px.size();
  };
  EXPECT_GT(bytes_per_pixel(Wire::kRaw), 12.0);
  EXPECT_LT(bytes_per_pixel(Wire::kRgb8), 0.5);
  EXPECT_LT(bytes_per_pixel(Wire::kPng), 0.5);
  EXPECT_LT(bytes_per_pixel(Wire::kFloat), 6.0);
}

// The simulator sizes raw bands by RawBandBytes; it must be what AppendBand writes.
TEST(ClusterWire, RawBandBytesIsWhatARawBandTakes) {
  const int width = 37, rows = 3;
  std::vector<RGB> px(static_cast<size_t>(width) * rows, RGB(0.25f));
  std::vector<PixelOrigin> origins(px.size(), PixelOrigin::kTraced);
  std::string m;
  EXPECT_EQ(AppendBand(&m, Wire::kRaw, BandFacts{}, px.data(), nullptr, width, rows),
            RawBandBytes(width, rows, false));
  EXPECT_EQ(m.size(), RawBandBytes(width, rows, false));
  const size_t with_map =
      AppendBand(&m, Wire::kRaw, BandFacts{}, px.data(), origins.data(), width, rows);
  EXPECT_GT(with_map, RawBandBytes(width, rows, false));
  EXPECT_LE(with_map, RawBandBytes(width, rows, true));
}

TEST(ClusterWire, JobBlockSpanAndReportRoundTrip) {
  JobBlock job;
  job.begin = 3;
  job.end = 300;
  job.first_row = 3;
  job.last_row = 299;
  job.width = 1800;
  job.height = 1200;
  job.scene_hash = 0x0123456789abcdefull;
  job.settings = "aa=4 step=3 koef=3";
  const JobBlock back = DecodeJobBlock(EncodeJobBlock(job));
  EXPECT_EQ(back.begin, 3);
  EXPECT_EQ(back.end, 300);
  EXPECT_EQ(back.last_row, 299);
  EXPECT_EQ(back.width, 1800);
  EXPECT_EQ(back.scene_hash, job.scene_hash);
  EXPECT_EQ(back.settings, job.settings);
  std::string cut = EncodeJobBlock(job);
  cut.pop_back();
  EXPECT_THROW(DecodeJobBlock(cut), RuntimeFailure);
  EXPECT_THROW(DecodeJobBlock(EncodeJobBlock(job) + "x"), RuntimeFailure);

  int b = -1, e = -1;
  DecodeSpan(EncodeSpan(7, 19), &b, &e);
  EXPECT_EQ(b, 7);
  EXPECT_EQ(e, 19);
  EXPECT_THROW(DecodeSpan(EncodeSpan(9, 2), &b, &e), RuntimeFailure);

  // A sequence's chunk names its frame, and its band messages carry the frame first.
  int f = -1;
  DecodeFrameSpan(EncodeFrameSpan(41, 5, 12), &f, &b, &e);
  EXPECT_EQ(f, 41);
  EXPECT_EQ(b, 5);
  EXPECT_EQ(e, 12);
  EXPECT_THROW(DecodeFrameSpan(EncodeFrameSpan(-1, 0, 1), &f, &b, &e), RuntimeFailure);
  EXPECT_THROW(DecodeFrameSpan(EncodeSpan(0, 1), &f, &b, &e), RuntimeFailure);
  EXPECT_EQ(SplitFrameBands(FrameBandsHeader(239) + "bands", &f), "bands");
  EXPECT_EQ(f, 239);
  EXPECT_THROW(SplitFrameBands("ab", &f), RuntimeFailure);

  // Distinct values in every field, so that a dropped or swapped field shows.
  RankReport r;
  r.rows = 600;
  r.stats.rays.primary = 1;
  r.stats.rays.shadow = 2;
  r.stats.rays.secondary = 3;
  r.stats.traced_pixels = 4;
  r.stats.interpolated_pixels = 5;
  r.stats.probe_rays = 6;
  r.busy_seconds = 1.5;
  r.messages = 601;
  r.bytes_sent = 12345;
  const RankReport rb = DecodeReport(EncodeReport(r));
  EXPECT_EQ(rb.rows, 600);
  EXPECT_EQ(rb.stats.rays.primary, 1u);
  EXPECT_EQ(rb.stats.rays.shadow, 2u);
  EXPECT_EQ(rb.stats.rays.secondary, 3u);
  EXPECT_EQ(rb.stats.traced_pixels, 4u);
  EXPECT_EQ(rb.stats.interpolated_pixels, 5u);
  EXPECT_EQ(rb.stats.probe_rays, 6u);
  EXPECT_EQ(rb.busy_seconds, 1.5);
  EXPECT_EQ(rb.messages, 601u);
  EXPECT_EQ(rb.bytes_sent, 12345u);
  EXPECT_THROW(DecodeReport(EncodeReport(r) + "x"), RuntimeFailure);
}

TEST(ClusterJournal, ParsesRowsAndStopsAtATornRecord) {
  const int width = 3;
  RGB a[width] = {{1, 2, 3}, {4, 5, 6}, {7, 8, 9}};
  RGB b[width] = {{0.5f, 0, 0}, {0, 0.5f, 0}, {0, 0, 0.5f}};
  PixelOrigin o[width] = {PixelOrigin::kTraced, PixelOrigin::kInterpolated, PixelOrigin::kTraced};
  const std::string header = JournalHeader("scene=ab size=3x4 aa=4", width, 4);
  EXPECT_EQ(header, "rowtrace-journal 1\nwidth=3 height=4\nsettings=scene=ab size=3x4 aa=4\n");
  const std::string rec1 = JournalRecord(2, a, o, width),
                    rec2 = JournalRecord(0, b, nullptr, width);
  std::string bytes = header + rec1 + rec2;
  JournalContents c = ParseJournal(bytes, "j");
  EXPECT_EQ(c.width, 3);
  EXPECT_EQ(c.height, 4);
  EXPECT_EQ(c.settings, "scene=ab size=3x4 aa=4");
  ASSERT_EQ(c.rows.size(), 2u);
  EXPECT_EQ(c.rows[0].row, 2);
  EXPECT_EQ(std::memcmp(c.rows[0].colors.data(), a, sizeof a), 0);
  EXPECT_EQ(c.rows[0].origins[1], PixelOrigin::kInterpolated);
  EXPECT_EQ(c.rows[1].row, 0);
  EXPECT_EQ(c.valid_bytes, bytes.size());

  // The process died while writing the second record: only the first counts.
  c = ParseJournal(header + rec1 + rec2.substr(0, rec2.size() - 5), "j");
  EXPECT_EQ(c.rows.size(), 1u);
  EXPECT_EQ(c.valid_bytes, header.size() + rec1.size());
  // A flipped byte fails the checksum.
  std::string flipped = header + rec1 + rec2;
  flipped[header.size() + rec1.size() + 20] ^= 1;
  EXPECT_EQ(ParseJournal(flipped, "j").rows.size(), 1u);
  // A row outside the image ends it too.
  EXPECT_EQ(ParseJournal(header + JournalRecord(4, a, o, width), "j").rows.size(), 0u);

  EXPECT_THROW(ParseJournal("", "j"), UsageError);
  EXPECT_THROW(ParseJournal("rowtrace-journal 2\nwidth=3 height=4\nsettings=x\n", "j"), UsageError);
  EXPECT_THROW(ParseJournal("rowtrace-journal 1\nwidth=0 height=4\nsettings=x\n", "j"), UsageError);
  EXPECT_THROW(ParseJournal("rowtrace-journal 1\nwidth=3 height=4\n", "j"), UsageError);
}

// What is not a plain journal file is refused before it is read: --checkpoint /dev/zero
// --resume read the device until memory ran out.
TEST(ClusterJournal, ReadingRefusesDevicesStrangersAndGiantsUnread) {
  const auto message = [](const std::string& path, uint64_t most) {
    try {
      ReadJournalBytes(path, most);
    } catch (const UsageError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message("/dev/zero", 1000), "/dev/zero is not a rowtrace journal: not a plain file");
  EXPECT_EQ(message(::testing::TempDir(), 1000),
            ::testing::TempDir() + " is not a rowtrace journal: not a plain file");
  const std::string path = ::testing::TempDir() + "/rowtrace_cluster_test.stranger";
  std::ofstream(path) << "P6\n3 4\n255\n" << std::string(36, 'x');
  EXPECT_EQ(message(path, 1000),
            path + " is not a rowtrace journal: first line is not 'rowtrace-journal 1'");
  EXPECT_EQ(JournalSettingsAt(path), "");
  std::ofstream(path) << JournalHeader("scene=ab", 3, 4) << std::string(2000, 'r');
  EXPECT_EQ(message(path, 1000).find(" is not a journal of this render: "), path.size());
  EXPECT_EQ(ReadJournalBytes(path, MostJournalBytes(3, 4)).size(),
            2000 + JournalHeader("scene=ab", 3, 4).size());
  EXPECT_EQ(JournalSettingsAt(path), "scene=ab");
  EXPECT_EQ(JournalSettingsAt("/dev/zero"), "");
  std::remove(path.c_str());
}

TEST(ClusterJournal, ResumeChecksSettingsAndAppendsAfterTheLastGoodRow) {
  const std::string path = ::testing::TempDir() + "/rowtrace_cluster_test.journal";
  const int width = 2;
  RGB row[width] = {{1, 1, 1}, {2, 2, 2}};
  PixelOrigin o[width] = {};
  {
    auto j = Journal::Create(path, "s1", width, 3);
    j->Append(1, row, o);
  }
  {  // a torn record at the end, as after a crash
    std::ofstream(path, std::ios::app) << "ROW1xx";
  }
  JournalContents c;
  EXPECT_THROW(Journal::Resume(path, "s2", width, 3, &c), UsageError);
  EXPECT_THROW(Journal::Resume(path, "s1", width, 4, &c), UsageError);
  EXPECT_THROW(Journal::Resume(path + ".missing", "s1", width, 3, &c), UsageError);
  {
    auto j = Journal::Resume(path, "s1", width, 3, &c);
    ASSERT_EQ(c.rows.size(), 1u);
    j->Append(2, row, o);
  }
  auto j = Journal::Resume(path, "s1", width, 3, &c);
  ASSERT_EQ(c.rows.size(), 2u);
  EXPECT_EQ(c.rows[1].row, 2);
  j.reset();
  std::remove(path.c_str());
}

}  // namespace
}  // namespace rowtrace
