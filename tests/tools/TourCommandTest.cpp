// travex tour on the tiny world: the cli.md contract for bad input (the tours an exploration's
// model drives are in ExploreCommandTest.cpp, which explores first).

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tools/TinyCommand.hpp"

namespace {

class TourCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kTiny / "world.yaml")) GTEST_SKIP() << "datasets/worlds/tiny is missing";
    dir_ = fs::temp_directory_path() / ("travex-tour-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(TourCommand, BadInputIsExitTwoWithOneLine) {
  std::string err;
  EXPECT_EQ(travex("tour --world '" + kTiny.string() +
                       "' --tour tour1 --navigator learned --out '" + (dir_ / "z").string() + "'",
                   dir_ / "l3", &err),
            2);
  EXPECT_NE(err.find("--model"), std::string::npos) << err;
  EXPECT_EQ(travex("tour --world '" + kTiny.string() +
                       "' --tour tour1 --navigator oracle --model /no/such/model --out '" +
                       (dir_ / "v").string() + "'",
                   dir_ / "l5", &err),
            2);
  EXPECT_NE(err.find("--model"), std::string::npos) << err;
  EXPECT_NE(err.find("drop --model"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  // A model folder whose navigation.yaml is a folder was an internal error (exit 1).
  fs::create_directories(dir_ / "model" / "navigation.yaml");
  EXPECT_EQ(travex("tour --world '" + kTiny.string() + "' --tour tour1 --model '" +
                       (dir_ / "model").string() + "' --out '" + (dir_ / "m").string() + "'",
                   dir_ / "l6", &err),
            2);
  EXPECT_NE(err.find("no navigation model here"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_EQ(travex("tour --world '" + kTiny.string() + "' --tour nope --out '" +
                       (dir_ / "w").string() + "'",
                   dir_ / "l4", &err),
            2);
  EXPECT_NE(err.find("--tour: world tiny: no tour named 'nope'"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(dir_ / "w" / "summary.json"));
}

TEST_F(TourCommand, AModelItRefusesLeavesThePreviousOutputsAndNoNewFolder) {
  // A model of tiny whose gaits are listed in another order: refused with exit 2. It was refused
  // only inside the tour, after --out had been made and its previous summary.json removed.
  ASSERT_EQ(travex("explore --world '" + kTiny.string() + "' --max-time 1 --out '" +
                       (dir_ / "e").string() + "'",
                   dir_ / "l1"),
            0);
  const fs::path nav = dir_ / "e" / "model" / "navigation.yaml";
  std::string yaml;
  {
    std::ifstream in(nav);
    std::stringstream ss;
    ss << in.rdbuf();
    yaml = ss.str();
  }
  const auto at = yaml.find("gaits: [fast, tall]");
  ASSERT_NE(at, std::string::npos) << yaml;
  yaml.replace(at, 19, "gaits: [tall, fast]");
  std::ofstream(nav) << yaml;
  const std::string tour = "tour --world '" + kTiny.string() + "' --tour tour1";
  ASSERT_EQ(travex(tour + " --out '" + (dir_ / "t").string() + "'", dir_ / "l2"), 0);
  ASSERT_TRUE(fs::exists(dir_ / "t" / "summary.json"));
  for (const char* out : {"t", "n"}) {
    std::string err;
    EXPECT_EQ(travex(tour + " --model '" + (dir_ / "e" / "model").string() + "' --out '" +
                         (dir_ / out).string() + "'",
                     dir_ / (std::string("l3") + out), &err),
              2)
        << out;
    EXPECT_NE(err.find("--model: gait 'tall' is not the world's gait 'fast'"), std::string::npos)
        << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  }
  EXPECT_TRUE(fs::exists(dir_ / "t" / "summary.json"));
  EXPECT_FALSE(fs::exists(dir_ / "n"));
}

}  // namespace
