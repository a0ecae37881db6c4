// travex gtsp: the cli.md contract (one JSON object on stdout, exit 2 with one line on bad input).

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

const fs::path kInstances = fs::path(TRAVEX_SHARED_DATA) / "gtsplib" / "instances";

struct CommandRun {
  int code = -1;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Runs `travex gtsp ARGS` in `cwd`, capturing stdout and stderr.
CommandRun runGtsp(const std::string& args, const fs::path& cwd) {
  const fs::path out = cwd / "stdout.txt", err = cwd / "stderr.txt";
  const std::string cmd = "cd '" + cwd.string() + "' && '" + std::string(TRAVEX_EXE) + "' gtsp " +
                          args + " > '" + out.string() + "' 2> '" + err.string() + "'";
  const int status = std::system(cmd.c_str());
  CommandRun r;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  fs::remove(out);
  fs::remove(err);
  return r;
}

class GtspCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("travex_gtsp_cmd_" +
            std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

}  // namespace

TEST_F(GtspCommand, PrintsOneJsonObjectAndWritesNothing) {
  const fs::path f = kInstances / "11eil51.gtsp";
  if (!fs::exists(f)) GTEST_SKIP() << "GTSPLIB data missing: " << f;
  const CommandRun r = runGtsp("'" + f.string() + "'", dir_);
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
  const CommandRun a = runGtsp("'" + f.string() + "' --iterations 300 --seed 5 --out res", dir_);
  ASSERT_EQ(a.code, 0) << a.err;
  const auto ja = nlohmann::json::parse(a.out);
  EXPECT_EQ(ja["iterations"], 300);
  EXPECT_EQ(ja["seed"], 5);
  ASSERT_TRUE(fs::exists(dir_ / "res" / "summary.json"));
  const auto summary = nlohmann::json::parse(slurp(dir_ / "res" / "summary.json"));
  EXPECT_EQ(summary["cost"], ja["cost"]);
  EXPECT_TRUE(summary.contains("parameters"));
  // Same seed and budget: the same tour.
  const CommandRun b = runGtsp("'" + f.string() + "' --iterations 300 --seed 5", dir_);
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(nlohmann::json::parse(b.out)["tour"], ja["tour"]);
  // The greedy baseline is never better than the optimum 9711.
  const CommandRun g = runGtsp("'" + f.string() + "' --method greedy", dir_);
  ASSERT_EQ(g.code, 0) << g.err;
  EXPECT_GE(nlohmann::json::parse(g.out)["cost"].get<int>(), 9711);
}

TEST_F(GtspCommand, MalformedInstanceExitsTwoWithOneLine) {
  const fs::path bad = dir_ / "bad.gtsp";
  std::ofstream(bad)
      << "NAME: bad\nTYPE: GTSP\nDIMENSION: 3\nGTSP_SETS: 2\nEDGE_WEIGHT_TYPE: EUC_2D\n"
         "NODE_COORD_SECTION\n1 0 0\n2 1 1\n3 2 2\nGTSP_SET_SECTION\n1 1 2 -1\n2 2 3 -1\nEOF\n";
  const CommandRun r = runGtsp("'" + bad.string() + "'", dir_);
  EXPECT_EQ(r.code, 2);
  EXPECT_TRUE(r.out.empty());
  ASSERT_FALSE(r.err.empty());
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << r.err;  // one line
  EXPECT_NE(r.err.find("bad.gtsp"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("node 2 is in set 1 and in set 2"), std::string::npos) << r.err;

  const CommandRun missing = runGtsp("'" + (dir_ / "nope.gtsp").string() + "'", dir_);
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("cannot open"), std::string::npos) << missing.err;
}

TEST_F(GtspCommand, BadFlagsExitTwo) {
  const fs::path f = kInstances / "11eil51.gtsp";
  if (!fs::exists(f)) GTEST_SKIP() << "GTSPLIB data missing: " << f;
  for (const std::string flags :
       {"--iterations 0", "--time-limit -1", "--method lkh", "--iterations x"}) {
    const CommandRun r = runGtsp("'" + f.string() + "' " + flags, dir_);
    EXPECT_EQ(r.code, 2) << flags;
    EXPECT_TRUE(r.out.empty()) << flags;
    EXPECT_FALSE(r.err.empty()) << flags;
  }
}
