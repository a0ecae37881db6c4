// travex gtsp: the cli.md contract (one JSON object on stdout, exit 2 with one line on bad input).

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "tools/RunTravex.hpp"

namespace fs = std::filesystem;

namespace {

using travex::test::RunResult;
using travex::test::runTravex;
using travex::test::slurp;

const fs::path kInstances = fs::path(TRAVEX_SHARED_DATA) / "gtsplib" / "instances";

/// Runs `travex gtsp ARGS` in `cwd`, capturing stdout and stderr.
RunResult runGtsp(std::vector<std::string> args, const fs::path& cwd) {
  args.insert(args.begin(), "gtsp");
  return runTravex(args, cwd);
}

class GtspCommand : public ::testing::Test {
 protected:
  travex::test::TempDir tmp_{"travex-gtsp"};
  const fs::path dir_ = tmp_.path();
};

}  // namespace

TEST_F(GtspCommand, PrintsOneJsonObjectAndWritesNothing) {
  const fs::path f = kInstances / "11eil51.gtsp";
  if (!fs::exists(f)) GTEST_SKIP() << "GTSPLIB data missing: " << f;
  const RunResult r = runGtsp({f.string()}, dir_);
  ASSERT_EQ(r.code, 0) << r.err;
  // Exactly one line of JSON.
  ASSERT_FALSE(r.out.empty());
  EXPECT_EQ(r.out.find('\n'), r.out.size() - 1);
  const auto j = nlohmann::json::parse(r.out);
  for (const char* key : {"name", "cost", "tour", "time_s", "sets", "nodes"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j["name"], "11eil51");
  EXPECT_EQ(j["cost"], 174);
  EXPECT_TRUE(j["cost"].is_number_integer());
  EXPECT_EQ(j["sets"], 11);
  EXPECT_EQ(j["nodes"], 51);
  ASSERT_EQ(j["tour"].size(), 11u);
  for (const auto& v : j["tour"]) {
    EXPECT_GE(v.get<int>(), 1);  // 1-based ids
    EXPECT_LE(v.get<int>(), 51);
  }
  EXPECT_GE(j["time_s"].get<double>(), 0.0);
  // Without --out nothing is written.
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(GtspCommand, FlagsAndOutFolder) {
  const fs::path f = kInstances / "20kroA100.gtsp";
  if (!fs::exists(f)) GTEST_SKIP() << "GTSPLIB data missing: " << f;
  const RunResult a =
      runGtsp({f.string(), "--iterations", "300", "--seed", "5", "--out", "res"}, dir_);
  ASSERT_EQ(a.code, 0) << a.err;
  const auto ja = nlohmann::json::parse(a.out);
  EXPECT_EQ(ja["iterations"], 300);
  EXPECT_EQ(ja["seed"], 5);
  ASSERT_TRUE(fs::exists(dir_ / "res" / "summary.json"));
  const auto summary = nlohmann::json::parse(slurp(dir_ / "res" / "summary.json"));
  EXPECT_EQ(summary["cost"], ja["cost"]);
  EXPECT_TRUE(summary.contains("parameters"));
  // Same seed and budget: the same tour.
  const RunResult b = runGtsp({f.string(), "--iterations", "300", "--seed", "5"}, dir_);
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(nlohmann::json::parse(b.out)["tour"], ja["tour"]);
  // The greedy baseline is never better than the optimum 9711.
  const RunResult g = runGtsp({f.string(), "--method", "greedy"}, dir_);
  ASSERT_EQ(g.code, 0) << g.err;
  EXPECT_GE(nlohmann::json::parse(g.out)["cost"].get<int>(), 9711);
}

TEST_F(GtspCommand, MalformedInstanceExitsTwoWithOneLine) {
  const fs::path bad = dir_ / "bad.gtsp";
  std::ofstream(bad)
      << "NAME: bad\nTYPE: GTSP\nDIMENSION: 3\nGTSP_SETS: 2\nEDGE_WEIGHT_TYPE: EUC_2D\n"
         "NODE_COORD_SECTION\n1 0 0\n2 1 1\n3 2 2\nGTSP_SET_SECTION\n1 1 2 -1\n2 2 3 -1\nEOF\n";
  const RunResult r = runGtsp({bad.string()}, dir_);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.out.empty());
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;  // one line
  EXPECT_NE(r.err.find("bad.gtsp"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("node 2 is in set 1 and in set 2"), std::string::npos) << r.err;

  const RunResult missing = runGtsp({(dir_ / "nope.gtsp").string()}, dir_);
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("cannot open"), std::string::npos) << missing.err;

  // A folder was "empty file"; binary data (a device like /dev/zero, read whole into memory
  // before, 587 MB in 3 s) is refused at its first NUL byte.
  for (const auto& [input, needle] : std::vector<std::pair<std::string, std::string>>{
           {dir_.string(), "is a folder, not a GTSPLIB file"},
           {"/dev/zero", "binary data (a NUL byte at offset 0), not a GTSPLIB text file"}}) {
    const RunResult r = runGtsp({input}, dir_);
    EXPECT_EQ(r.code, 2) << input;
    EXPECT_TRUE(r.out.empty()) << input;
    EXPECT_EQ(travex::test::lineCount(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find(input + ": " + needle), std::string::npos) << r.err;
  }
}

TEST_F(GtspCommand, AnInstanceBeyondTheExactSolversLimitNamesTheMethodFlag) {
  const fs::path f = kInstances / "21eil101.gtsp";
  if (!fs::exists(f)) GTEST_SKIP() << "GTSPLIB data missing: " << f;
  const RunResult r = runGtsp({f.string(), "--method", "exact"}, dir_);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.out.empty());
  EXPECT_EQ(travex::test::lineCount(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("--method exact: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("21 sets exceed its limit of 20"), std::string::npos) << r.err;
}

TEST_F(GtspCommand, BadFlagsExitTwo) {
  const fs::path f = kInstances / "11eil51.gtsp";
  if (!fs::exists(f)) GTEST_SKIP() << "GTSPLIB data missing: " << f;
  for (const std::vector<std::string>& flags :
       std::vector<std::vector<std::string>>{{"--iterations", "0"},
                                             {"--time-limit", "-1"},
                                             // strtod's hexadecimal: 1 s nobody wrote.
                                             {"--time-limit", "0x1"},
                                             {"--method", "lkh"},
                                             {"--iterations", "x"},
                                             // CLI11 alone wraps "-1" to 2^64 - 1 and saturates
                                             // an overflow: a seed nobody gave.
                                             {"--seed", "-1"},
                                             {"--seed", "18446744073709551616"},
                                             // Saturated to 2^63 - 1 iterations: a solve that
                                             // never ends.
                                             {"--iterations", "99999999999999999999"},
                                             {"--iterations", "1000000001"},
                                             {"--trials", "-1"},
                                             {"--trials", "4294967296"}}) {
    std::vector<std::string> args{f.string()};
    args.insert(args.end(), flags.begin(), flags.end());
    const RunResult r = runGtsp(args, dir_);
    EXPECT_EQ(r.code, 2) << flags[0] << " " << flags[1];
    EXPECT_TRUE(r.out.empty()) << flags[0] << " " << flags[1];
    EXPECT_EQ(travex::test::lineCount(r.err), 1u) << flags[0] << " " << flags[1] << ": " << r.err;
    EXPECT_NE(r.err.find(flags[0]), std::string::npos) << r.err;
    // Flag errors name the subcommand, as its other errors do (they began "travex: ").
    EXPECT_EQ(r.err.rfind("travex gtsp: ", 0), 0u) << r.err;
  }
}
