// travex explore on the tiny world: the cli.md contract end to end, and the tours its model drives
// (the tour command's own cases are in TourCommandTest.cpp).

#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tools/TinyCommand.hpp"

namespace {

class ExploreCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kTiny / "world.yaml")) GTEST_SKIP() << "datasets/worlds/tiny is missing";
    dir_ = fs::temp_directory_path() / ("travex-explore-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(ExploreCommand, SameSeedGivesIdenticalSummariesAndTheModelDrivesTours) {
  for (const char* run : {"a", "b"})
    ASSERT_EQ(travex("explore --world '" + kTiny.string() + "' --seed 7 --out '" +
                         (dir_ / run).string() + "'",
                     dir_ / (std::string(run) + "-log")),
              0);
  json a = readJson(dir_ / "a" / "summary.json"), b = readJson(dir_ / "b" / "summary.json");
  for (const char* key : {"world", "method", "seed", "finished", "reason", "exploration_time_s",
                          "path_length_m", "explored_area_m2", "goals_reached", "gait_time_s",
                          "stuck_events", "wall_time_s", "parameters"})
    EXPECT_TRUE(a.contains(key)) << key;
  EXPECT_TRUE(a["finished"].get<bool>()) << a["reason"];
  a.erase("wall_time_s");
  b.erase("wall_time_s");
  EXPECT_EQ(a, b);
  EXPECT_TRUE(fs::exists(dir_ / "a" / "map" / "octomap.ot"));
  EXPECT_TRUE(fs::exists(dir_ / "a" / "map" / "grid" / "grid.tif"));
  // map/ is laid out as travex map writes it, summary.json keys included (cli.md).
  const json m = readJson(dir_ / "a" / "map" / "summary.json");
  for (const char* key : {"inputs", "points_in", "points_used", "points_rejected", "local_origin",
                          "resolution", "cells_known", "area_known_m2", "elevation_min",
                          "elevation_max", "passable_fraction", "octree_nodes", "parameters"})
    EXPECT_TRUE(m.contains(key)) << key;
  std::size_t rejected = 0;
  for (const auto& [reason, n] : m["points_rejected"].items()) rejected += n.get<std::size_t>();
  EXPECT_GT(m["points_used"].get<std::size_t>(), 0u);
  EXPECT_EQ(m["points_in"].get<std::size_t>(), m["points_used"].get<std::size_t>() + rejected);
  EXPECT_EQ(m, readJson(dir_ / "b" / "map" / "summary.json"));
  EXPECT_TRUE(fs::exists(dir_ / "a" / "model" / "navigation.yaml"));
  EXPECT_TRUE(fs::exists(dir_ / "a" / "figures" / "exploration_path.png"));

  // The saved model drives the learned navigator; the baseline needs no model.
  const std::string model = (dir_ / "a" / "model").string();
  std::string err;
  ASSERT_EQ(
      travex("tour --world '" + kTiny.string() + "' --tour tour1 --navigator learned --model '" +
                 model + "' --out '" + (dir_ / "learned").string() + "'",
             dir_ / "learned-log", &err),
      0);
  EXPECT_EQ(err.find("note:"), std::string::npos) << err;
  // The model records its world; one from another world is accepted with a note.
  {
    std::ifstream in(dir_ / "a" / "model" / "navigation.yaml");
    std::stringstream yaml;
    yaml << in.rdbuf();
    ASSERT_NE(yaml.str().find("world: tiny"), std::string::npos) << yaml.str();
    fs::copy(dir_ / "a" / "model", dir_ / "other-model", fs::copy_options::recursive);
    std::string text = yaml.str();
    text.replace(text.find("world: tiny"), 11, "world: elsewhere");
    std::ofstream(dir_ / "other-model" / "navigation.yaml") << text;
  }
  ASSERT_EQ(
      travex("tour --world '" + kTiny.string() + "' --tour tour1 --navigator learned --model '" +
                 (dir_ / "other-model").string() + "' --out '" + (dir_ / "other").string() + "'",
             dir_ / "other-log", &err),
      0);
  EXPECT_NE(err.find("note: --model was learned on world 'elsewhere', not on 'tiny'"),
            std::string::npos)
      << err;
  // Refused on another world (its map does not hold the tour): one line, naming the model's
  // world, and no separate note.
  const fs::path small = kTiny.parent_path() / "courtyard-small";
  ASSERT_EQ(
      travex("tour --world '" + small.string() + "' --tour tour1 --navigator learned --model '" +
                 model + "' --out '" + (dir_ / "foreign").string() + "'",
             dir_ / "foreign-log", &err),
      2);
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("(the model was learned on world 'tiny')"), std::string::npos) << err;
  ASSERT_EQ(
      travex("tour --world '" + kTiny.string() + "' --tour tour1 --navigator baseline --out '" +
                 (dir_ / "baseline").string() + "'",
             dir_ / "baseline-log"),
      0);
  // The oracle, like the baseline, needs no model: it plans on the world's true costs.
  ASSERT_EQ(travex("tour --world '" + kTiny.string() + "' --tour tour1 --navigator oracle --out '" +
                       (dir_ / "oracle").string() + "'",
                   dir_ / "oracle-log"),
            0);
  const json l = readJson(dir_ / "learned" / "summary.json");
  const json base = readJson(dir_ / "baseline" / "summary.json");
  const json oracle = readJson(dir_ / "oracle" / "summary.json");
  ASSERT_TRUE(l["reached"].get<bool>());
  ASSERT_TRUE(base["reached"].get<bool>());
  ASSERT_TRUE(oracle["reached"].get<bool>());
  EXPECT_EQ(oracle["navigator"], "oracle");
  EXPECT_LT(oracle["total_s"].get<double>(), base["total_s"].get<double>());
  EXPECT_EQ(l["segments_s"].size(), 2u);
  // Segment 1 ends on turf: the learned model changes to the tall gait where the turf begins,
  // the baseline only after its fast gait has been stuck for a cost window (Section 5).
  EXPECT_LT(l["total_s"].get<double>(), base["total_s"].get<double>());
  // No tour is faster than its length over the clamped maximum speed (world-format.md).
  for (const json* t : {&l, &base})
    EXPECT_GE((*t)["total_s"].get<double>(),
              (*t)["path_length_m"].get<double>() / (0.05 * (1 + 3 * 0.05)) - 1e-6);
}

TEST_F(ExploreCommand, BadInputIsExitTwoWithOneLine) {
  std::string err;
  EXPECT_EQ(travex("explore --world /no/such/world --out '" + (dir_ / "x").string() + "'",
                   dir_ / "l1", &err),
            2);
  EXPECT_NE(err.find("/no/such/world"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  // The world's YAML file instead of its folder, and a world.yaml that is a folder (exit 1).
  EXPECT_EQ(travex("explore --world '" + (kTiny / "world.yaml").string() + "' --out '" +
                       (dir_ / "x").string() + "'",
                   dir_ / "l9", &err),
            2);
  EXPECT_NE(err.find("is a file; --world takes the world's folder"), std::string::npos) << err;
  fs::create_directories(dir_ / "w" / "world.yaml");
  EXPECT_EQ(travex("explore --world '" + (dir_ / "w").string() + "' --out '" +
                       (dir_ / "x").string() + "'",
                   dir_ / "l10", &err),
            2);
  EXPECT_NE(err.find("is a folder, not the world's YAML file"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_EQ(travex("explore --world '" + kTiny.string() + "' --method sideways --out '" +
                       (dir_ / "y").string() + "'",
                   dir_ / "l2", &err),
            2);
  EXPECT_NE(err.find("--method"), std::string::npos) << err;
  // An unknown name in a --config file names the file.
  std::ofstream(dir_ / "bad.yaml") << "bogus: 1\n";
  EXPECT_EQ(travex("explore --world '" + kTiny.string() + "' --config '" +
                       (dir_ / "bad.yaml").string() + "' --out '" + (dir_ / "u").string() + "'",
                   dir_ / "l8", &err),
            2);
  EXPECT_NE(err.find("bad.yaml: unknown parameter 'bogus'"), std::string::npos) << err;
  // A misspelt subcommand is named, not reported as a missing one.
  EXPECT_EQ(travex("explor --world '" + kTiny.string() + "'", dir_ / "l7", &err), 2);
  EXPECT_NE(err.find("unknown subcommand 'explor'"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  // A negative seed is refused, not wrapped to 2^64 - 3.
  EXPECT_EQ(travex("explore --world '" + kTiny.string() + "' --seed -3 --out '" +
                       (dir_ / "u").string() + "'",
                   dir_ / "l6", &err),
            2);
  EXPECT_NE(err.find("--seed"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  // strtod's hexadecimal ran 16 simulated seconds; --set max_time=0x10 was refused already.
  EXPECT_EQ(travex("explore --world '" + kTiny.string() + "' --max-time 0x10 --out '" +
                       (dir_ / "u").string() + "'",
                   dir_ / "l11", &err),
            2);
  EXPECT_NE(err.find("--max-time: must be a decimal number, got '0x10'"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(dir_ / "u"));
}

}  // namespace

TEST_F(ExploreCommand, ARunThatMapsNothingStillSucceedsAndSaysWhyItsEvaluationIsSkipped) {
  // localization_noise is in range at 100 m, and throws every point off the world: the map has no
  // known cell. The exploration ends (no goal can be pursued); its evaluation has nothing to
  // compare. That used to fail the run with exit 2 after map/, model/ and figures/ were written.
  const fs::path out = dir_ / "lost";
  std::string err;
  ASSERT_EQ(travex("explore --world '" + kTiny.string() +
                       "' --max-time 60 --set localization_noise=100 --out '" + out.string() + "'",
                   dir_ / "l", &err),
            0)
      << err;
  const json summary = readJson(out / "summary.json");
  EXPECT_FALSE(summary.at("finished").get<bool>());
  const json ev = readJson(out / "evaluation" / "summary.json");
  ASSERT_TRUE(ev.contains("skipped")) << ev.dump();
  EXPECT_NE(ev["skipped"].get<std::string>().find("no known cell"), std::string::npos) << ev.dump();
  EXPECT_FALSE(ev.contains("cost"));
}

TEST_F(ExploreCommand, ARunThatEndsBeforeItsFirstSpatialUpdateWritesItsMap) {
  // no_progress_timeout = 1 s ends the run before the first spatial goal identification (0.33 Hz),
  // so there is no information gain layer yet. Saving the map used to refuse it as an extra
  // layer of the wrong size (exit 2, no summary.json).
  const fs::path out = dir_ / "short";
  std::string err;
  ASSERT_EQ(travex("explore --world '" + kTiny.string() + "' --set no_progress_timeout=1 --out '" +
                       out.string() + "'",
                   dir_ / "l", &err),
            0)
      << err;
  const json summary = readJson(out / "summary.json");
  EXPECT_FALSE(summary.at("finished").get<bool>());
  EXPECT_NE(summary.at("reason").get<std::string>().find("no progress for 1 s"), std::string::npos)
      << summary.dump();
  EXPECT_TRUE(fs::exists(out / "map" / "grid" / "grid.tif"));
  EXPECT_TRUE(fs::exists(out / "figures" / "information_gain.png"));
}

TEST_F(ExploreCommand, AMapTooLargeForMemoryIsRefusedBeforeAnythingIsWritten) {
  // cell_size = 1e-4 m is in range, and would give tiny a map of 25000 x 20000 cells: the run used
  // to be killed by the kernel's out-of-memory killer after a minute. It is refused at once,
  // naming the parameter, and --out is not created.
  const fs::path out = dir_ / "huge";
  std::string err;
  EXPECT_EQ(travex("explore --world '" + kTiny.string() + "' --set cell_size=1e-4 --out '" +
                       out.string() + "'",
                   dir_ / "l", &err),
            2);
  EXPECT_NE(err.find("'cell_size' = 0.0001 m gives a map of 25000 x 20000 cells"),
            std::string::npos)
      << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(ExploreCommand, AFullDiskIsOneLineAndLeavesNoSummaryAndNoTemporaryFile) {
  // Under a file-size limit (as on a full disk) the outputs fail part-way: exit 2 naming the
  // file and the reason; an earlier run's summary.json, the mark of complete outputs, is gone
  // (a re-run replaced some of its files); no temporary file is left. The octree used to be
  // written truncated with exit 0.
  const fs::path out = dir_ / "full";
  fs::create_directories(out);
  std::ofstream(out / "summary.json") << "{\"seed\": 99, \"finished\": true}\n";
  const std::string cmd = "ulimit -f 40; '" + std::string(TRAVEX_EXE) + "' explore --world '" +
                          kTiny.string() + "' --max-time 60 --out '" + out.string() + "' 2> '" +
                          (dir_ / "err.txt").string() + "' > /dev/null";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  std::ifstream in(dir_ / "err.txt");
  std::stringstream text;
  text << in.rdbuf();
  const std::string err = text.str();
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("File too large"), std::string::npos) << err;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  for (const auto& e : fs::recursive_directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST_F(ExploreCommand, ASecondCommandIntoAFolderInUseIsRefused) {
  // Two runs into one --out each exited 0 over a mix of both runs' files.
  const fs::path world = fs::path(TRAVEX_SOURCE_DIR) / "datasets" / "worlds" / "courtyard-small";
  if (!fs::exists(world / "world.yaml")) GTEST_SKIP() << "courtyard-small is missing";
  const fs::path out = dir_ / "busy";
  fs::create_directories(dir_);
  const std::string first = "'" + std::string(TRAVEX_EXE) + "' explore --world '" + world.string() +
                            "' --max-time 2000 --out '" + out.string() +
                            "' > /dev/null 2>&1 & echo $! > '" + (dir_ / "pid").string() + "'";
  ASSERT_EQ(std::system(first.c_str()), 0);
  // The first holds the folder from when it makes it (after loading the world) to its end.
  for (int i = 0; i < 200 && !fs::exists(out); ++i) ::usleep(50000);
  ASSERT_TRUE(fs::exists(out));
  std::string err;
  EXPECT_EQ(travex("explore --world '" + kTiny.string() + "' --out '" + out.string() + "'",
                   dir_ / "second", &err),
            2);
  EXPECT_EQ(err, "travex explore: --out " + out.string() +
                     ": another travex command is writing into it\n");
  std::ifstream pid_file(dir_ / "pid");
  int pid = 0;
  pid_file >> pid;
  ASSERT_GT(pid, 0);
  ::kill(pid, SIGTERM);
  for (int i = 0; i < 200 && ::kill(pid, 0) == 0; ++i) ::usleep(50000);
  // Once it has ended the folder is free again.
  EXPECT_EQ(
      travex("explore --world '" + kTiny.string() + "' --max-time 30 --out '" + out.string() + "'",
             dir_ / "third", &err),
      0)
      << err;
}

TEST_F(ExploreCommand, ASignalIgnoredAtStartStaysIgnored) {
  // nohup ignores SIGHUP (and a shell's background jobs SIGINT): travex's cleanup handler
  // replaced that, and a nohup'ed run died when its terminal closed (exit 129).
  fs::create_directories(dir_);
  const std::string script = "trap '' HUP; '" + std::string(TRAVEX_EXE) + "' explore --world '" +
                             kTiny.string() + "' --max-time 120 --out '" + (dir_ / "hup").string() +
                             "' > /dev/null 2>&1 & p=$!; sleep 0.5; kill -HUP $p; wait $p; "
                             "echo $? > '" +
                             (dir_ / "rc").string() + "'";
  std::ofstream(dir_ / "hup.sh") << script << "\n";
  ASSERT_EQ(std::system(("bash '" + (dir_ / "hup.sh").string() + "'").c_str()), 0);
  std::ifstream rc(dir_ / "rc");
  int code = -1;
  rc >> code;
  EXPECT_EQ(code, 0);
  EXPECT_TRUE(fs::exists(dir_ / "hup" / "summary.json"));
}
