// travex params: the table names every parameter with its value in its own column, and agrees
// with --json.

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tools/RunTravex.hpp"

namespace {

using travex::test::RunResult;
using travex::test::runTravex;

/// The whitespace-separated first two fields of each table row (after the profile comment and
/// the header).
std::vector<std::pair<std::string, std::string>> tableRows(const std::string& out) {
  std::vector<std::pair<std::string, std::string>> rows;
  std::istringstream in(out);
  std::string line;
  int skipped = 0;
  while (std::getline(in, line)) {
    if (skipped < 2) {
      ++skipped;
      continue;
    }
    std::istringstream fields(line);
    std::string name, value;
    fields >> name >> value;
    rows.emplace_back(name, value);
  }
  return rows;
}

}  // namespace

TEST(ParamsCommand, EveryRowHoldsANameAndItsValueInSeparateColumns) {
  travex::test::TempDir tmp("travex-params");
  const RunResult table = runTravex({"params"}, tmp.path());
  ASSERT_EQ(table.code, 0) << table.err;
  const RunResult json = runTravex({"params", "--json"}, tmp.path());
  ASSERT_EQ(json.code, 0) << json.err;
  auto values = nlohmann::json::parse(json.out);
  values.erase("profile");  // the table prints it in its first line, "# profile: small"

  const auto rows = tableRows(table.out);
  ASSERT_EQ(rows.size(), values.size());
  for (const auto& [name, value] : rows) {
    ASSERT_TRUE(values.contains(name)) << "'" << name << "' is not a parameter name";
    EXPECT_EQ(value, values[name].dump()) << name;
  }
}

TEST(ParamsCommand, TheTableReadBackAsAConfigGivesTheSameParameters) {
  // A user may save the table as name: value lines and edit it into a --config file.
  travex::test::TempDir tmp("travex-params");
  const RunResult table = runTravex({"params", "--profile", "large"}, tmp.path());
  ASSERT_EQ(table.code, 0) << table.err;
  const std::string config = tmp.file("config.yaml");
  {
    std::ofstream f(config);
    for (const auto& [name, value] : tableRows(table.out)) f << name << ": " << value << "\n";
  }
  const RunResult fromConfig = runTravex({"params", "--json", "--config", config}, tmp.path());
  ASSERT_EQ(fromConfig.code, 0) << fromConfig.err;
  const RunResult large = runTravex({"params", "--json", "--profile", "large"}, tmp.path());
  ASSERT_EQ(large.code, 0) << large.err;
  auto got = nlohmann::json::parse(fromConfig.out);
  auto want = nlohmann::json::parse(large.out);
  got.erase("profile");  // --config sets values, not the profile
  want.erase("profile");
  EXPECT_EQ(got, want);
}

TEST(ParamsCommand, SharedFlagsAreCheckedAndAnExplicitOutRecordsTheParameters) {
  travex::test::TempDir tmp("travex-params-out");
  // params with --out writes summary.json with the effective parameters (it ignored --out).
  const RunResult r = runTravex({"params", "--set", "cost_loss=12", "--out", "p"}, tmp.path());
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(tmp.path() / "p" / "summary.json");
  ASSERT_TRUE(in);
  const auto sum = nlohmann::json::parse(in);
  EXPECT_DOUBLE_EQ(sum["parameters"]["cost_loss"].get<double>(), 12.0);
  EXPECT_EQ(sum["profile"], "small");
  // An unknown profile is refused (bench's own flag checks are in BenchCommandTest.cpp).
  for (const std::vector<std::string>& bad :
       {std::vector<std::string>{"params", "--profile", "nope"}}) {
    const RunResult b = runTravex(bad, tmp.path());
    EXPECT_EQ(b.code, 2) << bad[2] << ": " << b.err;
    EXPECT_NE(b.err.find(bad[2]), std::string::npos) << b.err;
    EXPECT_EQ(travex::test::lineCount(b.err), 1u) << b.err;
  }
}

TEST(ParamsCommand, AResultThatCannotReachStdoutIsExitTwo) {
  namespace fs = std::filesystem;
  // params and gtsp print their only result on stdout; /dev/full refuses it, and the command
  // said nothing and exited 0.
  if (!std::ifstream("/dev/full")) GTEST_SKIP() << "/dev/full is missing";
  const std::string err =
      (fs::temp_directory_path() / ("travex-params-full-" + std::to_string(::getpid()) + ".txt"))
          .string();
  const std::string cmd = "'" + std::string(TRAVEX_EXE) + "' params > /dev/full 2> '" + err + "'";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  std::ifstream in(err);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), "travex params: cannot write to standard output\n");
  fs::remove(err);
}
