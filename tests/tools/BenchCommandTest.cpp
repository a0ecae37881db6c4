// travex bench: its shared flags are checked like every subcommand's.

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "tools/RunTravex.hpp"

namespace {

using travex::test::RunResult;
using travex::test::runTravex;

}  // namespace

TEST(BenchCommand, SharedFlagsAreChecked) {
  travex::test::TempDir tmp("travex-bench");
  // bench took any --set and --profile and exited 0; it now checks them like every subcommand.
  for (const std::vector<std::string>& bad :
       {std::vector<std::string>{"bench", "--list", "--set", "bogus=1"},
        std::vector<std::string>{"bench", "--list", "--profile", "nope"}}) {
    const RunResult b = runTravex(bad, tmp.path());
    EXPECT_EQ(b.code, 2) << bad[2] << ": " << b.err;
    EXPECT_NE(b.err.find(bad[2]), std::string::npos) << b.err;
    EXPECT_EQ(travex::test::lineCount(b.err), 1u) << b.err;
  }
}

TEST(BenchCommand, NoNameIsExitTwoWithOneLineAndNothingOnStdout) {
  travex::test::TempDir tmp("travex-bench");
  // It printed the list to stdout first, which is not the JSON --json promises.
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"bench"}, std::vector<std::string>{"bench", "--json"}}) {
    const RunResult r = runTravex(args, tmp.path());
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(travex::test::lineCount(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find("give a benchmark name"), std::string::npos) << r.err;
  }
  const RunResult list = runTravex({"bench", "--list"}, tmp.path());
  EXPECT_EQ(list.code, 0) << list.err;
  EXPECT_NE(list.out.find("gtsp"), std::string::npos) << list.out;
}
