#include "sim/sim.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cluster/schedule.h"
#include "core/error.h"
#include "sim/report.h"

namespace rowtrace::sim {
namespace {

Profile Uniform(int bands, double seconds) {
  Profile p;
  p.seconds.assign(bands, seconds);
  p.rows.assign(bands, 1);
  p.width = 100;
  return p;
}

// Messages cost nothing and arrive at once; nobody waits to notice them.
Config FreeNetwork(Schedule schedule, int ranks) {
  Config c;
  c.schedule = schedule;
  c.ranks = ranks;
  c.threads = 1;
  c.ranks_per_node = 1;
  c.cores_per_node = 1;
  c.network = Network{"free", 0, 1e30, 0};
  c.local = c.network;
  c.poll = 0;
  c.worker_poll = 0;
  c.width = 100;
  return c;
}

TEST(SimOneRank, IsTheSumOfCosts) {
  Profile p = Uniform(50, 0.01);
  p.seconds[7] = 0.5;
  for (Schedule s : {Schedule::kPaper, Schedule::kInterleaved, Schedule::kDynamic}) {
    Config c = FreeNetwork(s, 1);
    c.poll = 1e-4;
    const Result r = Simulate(p, c);
    EXPECT_NEAR(r.seconds, p.Total(), 1e-12) << ToString(s);  // a finished band wakes the loop
    EXPECT_EQ(r.messages, 0u);
    EXPECT_NEAR(r.speedup, p.Total() / r.seconds, 1e-12);
  }
}

TEST(SimOneWorker, IsTheSumOfCostsPlusTheJobAndTheLastRow) {
  // Paper with two ranks: rank 0 sends the job block, the one worker renders every band
  // and sends each at once; each transfer hides behind the next band but the last, which
  // rank 0 notices `poll` after it arrived.
  const Profile p = Uniform(40, 0.01);
  Config c = FreeNetwork(Schedule::kPaper, 2);
  c.network = Network{"slow", 50e-6, 100e6, 2e-6};
  c.poll = 1e-4;
  const Result r = Simulate(p, c);
  const double job = c.network.latency + c.network.per_message + c.job_bytes / c.network.bandwidth;
  const double row =
      c.network.latency + c.network.per_message + (26 + 12.0 * 100) / c.network.bandwidth + c.poll;
  EXPECT_NEAR(r.seconds, job + p.Total() + row, 1e-9);
  EXPECT_EQ(r.messages, 1u + 40u);
  EXPECT_EQ(r.render_threads, 1);
  EXPECT_NEAR(r.efficiency, r.speedup / 2, 1e-12);  // rank 0 holds a core and renders nothing
}

TEST(SimUniform, PerfectSplitOnAFreeNetworkGivesSpeedupEqualToRanks) {
  const Profile p = Uniform(1200, 0.002);
  for (int n : {2, 3, 4, 8, 12}) {
    const Result r = Simulate(p, FreeNetwork(Schedule::kInterleaved, n));
    EXPECT_NEAR(r.speedup, n, 1e-9) << n;
    EXPECT_NEAR(r.efficiency, 1.0, 1e-9);
    EXPECT_EQ(r.limit, "none");
    // Dynamic finishes within a band of the ideal: chunks shrink to one band per thread.
    const Result d = Simulate(p, FreeNetwork(Schedule::kDynamic, n));
    EXPECT_LE(d.seconds, p.Total() / n + 0.002 + 1e-9) << n;
    EXPECT_GE(d.seconds, p.Total() / n - 1e-9) << n;
  }
  // Paper: N-1 workers share the bands evenly.
  const Result r = Simulate(p, FreeNetwork(Schedule::kPaper, 5));
  EXPECT_NEAR(r.speedup, 4, 1e-9);
  EXPECT_NEAR(r.efficiency, 0.8, 1e-9);
}

TEST(SimPaper, OneSlowBlockBoundsTheMakespan) {
  // Four workers of 25 bands each; the third block costs ten times as much.
  Profile p = Uniform(100, 0.001);
  for (int b = 50; b < 75; ++b) p.seconds[b] = 0.01;
  Config c = FreeNetwork(Schedule::kPaper, 5);
  c.network = NetworkPreset("1gbe");
  const Result r = Simulate(p, c);
  EXPECT_GE(r.seconds, 0.25);
  EXPECT_LE(r.seconds, 0.25 + 0.001);  // plus the job and the last row only
  EXPECT_NEAR(r.finish[3], r.seconds, 0.001);
  EXPECT_LT(r.finish[1], 0.03);
  EXPECT_EQ(r.limit, "imbalance");
  // Interleaved and dynamic spread the slow rows over every rank.
  EXPECT_LT(Simulate(p, FreeNetwork(Schedule::kInterleaved, 5)).seconds, 0.25 / 2);
  EXPECT_LT(Simulate(p, FreeNetwork(Schedule::kDynamic, 5)).seconds, 0.25 / 2);
}

TEST(SimPaper, MessagesAboveTheEagerLimitHoldTheNextOnesBack) {
  // The paper's worker sends by a blocking MPI_Send: past the eager limit it waits until
  // rank 0 has taken a message, and the bands finished meanwhile go together in the next.
  Profile p = Uniform(20, 1.5e-3);
  p.width = 1000;  // 12 KB bands
  Config c = FreeNetwork(Schedule::kPaper, 2);
  c.width = 1000;
  c.ranks_per_node = 2;
  c.cores_per_node = 2;
  c.poll = 1e-3;
  c.local.latency = 5e-3;
  c.local.eager_limit = 1 << 20;
  const Result eager = Simulate(p, c);
  EXPECT_EQ(eager.messages, 1u + 20u);  // the job, then each band alone
  c.local.eager_limit = 4096;
  const Result blocking = Simulate(p, c);
  EXPECT_LT(blocking.messages, eager.messages);
  EXPECT_GE(blocking.seconds, eager.seconds);
}

TEST(SimBands, WeighWhatTheProfileMeasured) {
  // The same bands, raw (12 bytes a pixel) and at the bytes a compact wire gave them, on
  // a slow link: the compact ones finish far sooner.
  Profile p = Uniform(200, 1e-4);
  p.width = 1000;
  p.bytes.assign(200, 300.0);  // 0.3 bytes a pixel
  Config c = FreeNetwork(Schedule::kInterleaved, 3);
  c.width = 1000;
  c.network = NetworkPreset("10mbit,100us");
  EXPECT_NEAR(c.network.bandwidth, 10e6 / 8, 1e-6);
  EXPECT_NEAR(c.network.latency, 100e-6, 1e-12);
  const Result compact = Simulate(p, c);
  EXPECT_LT(compact.bytes, 200u * 400u);
  c.raw_bands = true;
  const Result raw = Simulate(p, c);
  EXPECT_GT(raw.bytes, 130u * 12000u);  // the bands of ranks 1 and 2
  EXPECT_GT(raw.seconds, 10 * compact.seconds);
  EXPECT_EQ(raw.limit, "link");
}

TEST(SimNetwork, ParsesBandwidthAndLatency) {
  EXPECT_NEAR(NetworkPreset("1gbit").bandwidth, 125e6, 1e-3);
  EXPECT_NEAR(NetworkPreset("1gbit").latency, 50e-6, 1e-12);
  EXPECT_NEAR(NetworkPreset("20mbit,2ms").latency, 2e-3, 1e-12);
  EXPECT_NEAR(NetworkPreset("800kbit,1s").bandwidth, 1e5, 1e-6);
  for (const char* bad :
       {"fast", "100", "100mbit,", "100mbit,5", "-1gbit", "0mbit", "1gbit,1xs", "nangbit"})
    EXPECT_THROW(NetworkPreset(bad), UsageError) << bad;
}

TEST(SimLink, SaturatesWithCheapRowsAndLowBandwidth) {
  // 1000 px rows are 12 KB; at 1 MB/s each holds rank 0's link for 12 ms while it takes
  // 1 ms to render, so 16 workers wait on the link.
  Profile p = Uniform(320, 0.001);
  p.width = 1000;
  Config c = FreeNetwork(Schedule::kInterleaved, 17);
  c.width = 1000;
  c.network = Network{"thin", 10e-6, 1e6, 1e-6};
  const Result r = Simulate(p, c);
  const double per_row = c.network.per_message + (24 + 12.0 * 1000) / c.network.bandwidth;
  const double remote_rows = 320 - 320 / 17 - 1;  // rank 0 keeps its own rows
  EXPECT_GT(r.link_utilisation, 0.95);
  EXPECT_EQ(r.limit, "link");
  EXPECT_GE(r.seconds, remote_rows * per_row);
  EXPECT_LE(r.seconds, remote_rows * per_row + 0.05);
  EXPECT_LT(r.speedup, 1);
  // The same job on 100 Gb InfiniBand is bound by the work again.
  c.network = NetworkPreset("ib100");
  const Result fast = Simulate(p, c);
  EXPECT_LT(fast.link_utilisation, 0.1);
  EXPECT_GT(fast.speedup, 14);
}

TEST(SimCores, ThreadsBeyondTheCoresShareThem) {
  // Three single-threaded ranks on one node of two cores, equal work each: everyone runs at
  // 2/3 speed, so the job takes the total over the two cores.
  const Profile p = Uniform(300, 0.001);
  Config c = FreeNetwork(Schedule::kInterleaved, 3);
  c.ranks_per_node = 3;
  c.cores_per_node = 2;
  const Result r = Simulate(p, c);
  EXPECT_TRUE(r.oversubscribed);
  EXPECT_NEAR(r.seconds, p.Total() / 2, 1e-6);
  EXPECT_NEAR(r.busy_seconds, p.Total() * 1.5, 1e-6);  // each band takes 1.5 times as long
  // Paper with three ranks renders on two: no sharing.
  c.schedule = Schedule::kPaper;
  EXPECT_FALSE(Simulate(p, c).oversubscribed);
  EXPECT_NEAR(Simulate(p, c).seconds, p.Total() / 2, 1e-6);
}

TEST(SimDynamic, HandsOutChunksByTheClusterRule) {
  // One rank, one thread: rank 0 takes DynamicChunk for itself each time its queue is down
  // to RequestAheadThreshold, exactly as the MPI code's main loop does.
  const Profile p = Uniform(600, 0.001);
  const Result r = Simulate(p, FreeNetwork(Schedule::kDynamic, 1));
  int chunks = 0;
  for (int left = 600; left > 0; left -= DynamicChunk(left, 1, 1)) ++chunks;
  EXPECT_EQ(r.chunks, chunks);
  // Four ranks share the chunks; every worker's last request is answered with an empty one.
  const Result w = Simulate(p, FreeNetwork(Schedule::kDynamic, 4));
  EXPECT_GT(w.chunks, 4 * 4);
  EXPECT_GT(w.messages, 600u * 3 / 4);
  EXPECT_NEAR(w.speedup, 4, 4 * 0.002);
}

TEST(SimJson, RecordHasTheFieldsTheCommandPromises) {
  SimRun run;
  run.config = FreeNetwork(Schedule::kDynamic, 3);
  run.config.network = NetworkPreset("10gbe");
  run.result = Simulate(Uniform(30, 0.01), run.config);
  const nlohmann::ordered_json j = ToJson(run);
  for (const char* key :
       {"schedule", "workers", "seconds", "speedup", "efficiency", "link_utilisation", "network",
        "nodes", "threads", "limit", "oversubscribed"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["schedule"], "dynamic");
  EXPECT_EQ(j["workers"], 3);
  EXPECT_EQ(j["network"], "10gbe");
  EXPECT_DOUBLE_EQ(j["seconds"].get<double>(), run.result.seconds);
  EXPECT_DOUBLE_EQ(j["speedup"].get<double>(), run.result.speedup);
  EXPECT_DOUBLE_EQ(j["efficiency"].get<double>(), run.result.efficiency);
}

TEST(SimJson, CommandPrintsOneRecordPerScheduleAndRankCount) {
  const std::string dir = ::testing::TempDir() + "rowtrace_sim_" + std::to_string(::getpid());
  std::filesystem::create_directories(dir);
  {
    std::ofstream csv(dir + "/rows.csv");
    csv << "band,first_row,rows,seconds\n";
    for (int b = 0; b < 20; ++b) csv << b << "," << b << ",1," << 0.001 * (1 + b % 3) << "\n";
  }
  const std::string out = dir + "/out.json";
  const std::string cmd = std::string(ROWTRACE_BINARY) + " simulate --profile " + dir +
                          "/rows.csv --width 64 --workers 1-3 --json >" + out + " 2>/dev/null";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0);
  std::ifstream in(out);
  const nlohmann::json j = nlohmann::json::parse(in);
  ASSERT_EQ(j.size(), 9u);
  EXPECT_EQ(j[0]["schedule"], "paper");
  EXPECT_EQ(j[8]["schedule"], "dynamic");
  EXPECT_EQ(j[8]["workers"], 3);
  for (const auto& r : j) EXPECT_GT(r["seconds"].get<double>(), 0);
  // Without --width the profile cannot say how big a row is.
  const int bad = std::system((std::string(ROWTRACE_BINARY) + " simulate --profile " + dir +
                               "/rows.csv --json >/dev/null 2>&1")
                                  .c_str());
  EXPECT_EQ(WEXITSTATUS(bad), 2);
  std::filesystem::remove_all(dir);
}

TEST(SimProfile, ReadsTheRenderProfileAndReportsBadLines) {
  const Profile p =
      ParseProfile("band,first_row,rows,seconds\n0,0,1,0.5\n1,1,2,0.25\n", "rows.csv");
  ASSERT_EQ(p.seconds.size(), 2u);
  EXPECT_DOUBLE_EQ(p.Total(), 0.75);
  EXPECT_EQ(p.Rows(), 3);
  EXPECT_EQ(p.width, 0);
  EXPECT_EQ(ParseProfile("# width=640\nband,rows,seconds\n0,1,0.1\n", "p").width, 640);
  EXPECT_EQ(ParseProfile("band,rows,seconds,width\n0,1,0.1,320\n", "p").width, 320);
  try {
    ParseProfile("band,first_row,rows,seconds\n0,0,1,0.5\n1,1,1,fast\n", "rows.csv");
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("rows.csv:3: seconds: expected a number"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(ParseProfile("x,y\n", "p"), InputError);
  EXPECT_THROW(ParseProfile("band,rows,seconds\n1,1,0.1\n", "p"), InputError);  // band 0 missing
  EXPECT_THROW(ParseProfile("band,rows,seconds\n", "p"), InputError);
}

// Profiles no render could have written are refused at their line, where they once gave
// predictions of 2e10 seconds with exit 0.
TEST(SimProfile, RefusesBandsNoRenderCouldHaveWritten) {
  const auto error = [](const std::string& text) {
    try {
      ParseProfile(text, "p.csv");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error("band,first_row,rows,seconds\n0,0,2,0.5\n1,1,2,0.25\n"),
            "p.csv:3: first_row 1: expected 2, where the band before ends (bands may not overlap "
            "or leave gaps)");
  EXPECT_EQ(error("band,first_row,rows,seconds\n0,0,2,0.5\n1,3,2,0.25\n").substr(0, 20),
            "p.csv:3: first_row 3");
  EXPECT_EQ(error("band,rows,seconds\n0,2000000000,0.5\n"),
            "p.csv:2: rows: the bands reach past row 32768, the tallest image rowtrace renders");
  EXPECT_EQ(error("# width=200 wire=zzz\nband,rows,seconds\n0,1,0.5\n"),
            "p.csv:1: wire: expected png, rgb8, float or raw, not 'zzz'");
  EXPECT_EQ(error("# width=0\nband,rows,seconds\n0,1,0.5\n"),
            "p.csv:1: width: expected a whole number from 1 to 32768, not '0'");
  EXPECT_EQ(error("# width=200\nband,rows,seconds,bytes\n0,1,0.5,99999999999999999999\n"),
            "p.csv:3: bytes: 99999999999999999999 is more than a band of 1 rows can take on any "
            "wire");
  // What render --profile writes, raw floats and all, passes.
  EXPECT_EQ(error("# width=200 wire=raw\nband,first_row,rows,seconds,bytes\n0,0,4,0.1,10400\n"
                  "1,4,4,0.1,10400\n"),
            "no error");
}

TEST(SimWorkers, ParsesCountsRangesAndLists) {
  EXPECT_EQ(ParseWorkers("5"), std::vector<int>({5}));
  EXPECT_EQ(ParseWorkers("1-3"), std::vector<int>({1, 2, 3}));
  EXPECT_EQ(ParseWorkers("8,1-2,2"), std::vector<int>({1, 2, 8}));
  EXPECT_EQ(ParseWorkers("1-186").size(), 186u);
  EXPECT_THROW(ParseWorkers("0"), UsageError);
  EXPECT_THROW(ParseWorkers("3-1"), UsageError);
  EXPECT_THROW(ParseWorkers("a"), UsageError);
  EXPECT_THROW(NetworkPreset("wifi"), UsageError);
}

TEST(SimSummary, FindsWhereEfficiencyHalves) {
  // Rank 0's link saturates on a thin network: past some rank count the speedup stops.
  Profile p = Uniform(400, 0.002);
  Config c = FreeNetwork(Schedule::kDynamic, 1);
  c.width = 1000;
  c.network = Network{"thin", 10e-6, 20e6, 1e-6};
  std::vector<SimRun> runs;
  for (int n = 1; n <= 16; ++n) {
    SimRun run;
    run.config = c;
    run.config.ranks = n;
    run.result = Simulate(p, run.config);
    runs.push_back(run);
  }
  const Scaling s = Summarise(runs);
  EXPECT_GT(s.half_efficiency_workers, 2);
  EXPECT_EQ(s.limit, "link");
  EXPECT_NE(Describe(s).find("rank 0's link"), std::string::npos) << Describe(s);
}

}  // namespace
}  // namespace rowtrace::sim
