// travex tour on the tiny world: the cli.md contract for bad input (the tours an exploration's
// model drives are in ExploreCommandTest.cpp, which explores first).

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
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

}  // namespace
