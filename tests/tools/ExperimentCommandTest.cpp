// travex experiment on the tiny world: report.json and report.md as cli.md gives them, the
// model-free baseline and oracle once per seed, the figures, --resume, exit 2 with one line on
// bad input, what a signal to the experiment or to one of its runs does, and the progress bar's
// last line (no "done" when a run failed or the experiment was stopped).

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <tuple>
#include <vector>

#include "tools/RunTravex.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using travex::test::RunResult;
using travex::test::runTravex;
using travex::test::slurp;

const fs::path kTiny = fs::path(TRAVEX_SOURCE_DIR) / "datasets" / "worlds" / "tiny";

class ExperimentCommand : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!fs::exists(kTiny / "world.yaml")) GTEST_SKIP() << "datasets/worlds/tiny is missing";
  }
  travex::test::TempDir tmp_{"travex-experiment"};
  const fs::path dir_ = tmp_.path();
};

/// Each case (extra flags, a fragment the message must hold) run after `base`: exit 2, one line
/// naming the fragment, and no --out folder (`out_stem` + the case's number) made.
void expectRefusedBeforeAnyRun(
    const std::vector<std::string>& base,
    const std::vector<std::pair<std::vector<std::string>, std::string>>& cases,
    const fs::path& out_stem) {
  int k = 0;
  for (const auto& [flags, names] : cases) {
    const fs::path out = out_stem.string() + std::to_string(k++);
    std::vector<std::string> args = base;
    args.insert(args.end(), flags.begin(), flags.end());
    args.insert(args.end(), {"--out", out.string()});
    const RunResult r = runTravex(args);
    EXPECT_EQ(r.code, 2) << names << ": " << r.err;
    EXPECT_NE(r.err.find(names), std::string::npos) << r.err;
    EXPECT_EQ(travex::test::lineCount(r.err), 1u) << r.err;
    EXPECT_FALSE(fs::exists(out)) << names;
  }
}

void expectStats(const json& s, std::size_t n, const std::string& what) {
  ASSERT_TRUE(s.is_object()) << what;
  ASSERT_TRUE(s.contains("mean") && s.contains("std") && s.contains("values")) << what;
  const auto v = s["values"].get<std::vector<double>>();
  EXPECT_EQ(v.size(), n) << what;
  double sum = 0.0;
  for (double x : v) sum += x;
  if (!v.empty()) {
    EXPECT_NEAR(s["mean"].get<double>(), sum / v.size(), 1e-9) << what;
  } else {
    // Without a value there is no mean: 0.0 read as a tour driven in 0 s, or τ = 0.
    EXPECT_TRUE(s["mean"].is_null()) << what << ": " << s.dump();
    EXPECT_TRUE(s["std"].is_null()) << what << ": " << s.dump();
  }
}

struct ReferenceMannWhitney {
  double U = 0, p_less = 1, p_two_sided = 1;
  bool exact = false;
};

/// The Mann–Whitney test as Statistics.hpp specifies it, written out independently: U = #{a > b}
/// + ½ #{a = b}; without ties in the pooled sample the exact null distribution, here by
/// enumerating every assignment of the pooled values to a (C(4,2) = 6 for 2 vs 2, each equally
/// likely); with ties the normal approximation with tie and continuity corrections.
ReferenceMannWhitney referenceMannWhitney(const std::vector<double>& a,
                                          const std::vector<double>& b) {
  const auto u = [](const std::vector<double>& x, const std::vector<double>& y) {
    double s = 0;
    for (double p : x)
      for (double q : y) s += p > q ? 1.0 : p == q ? 0.5 : 0.0;
    return s;
  };
  ReferenceMannWhitney r;
  r.U = u(a, b);
  std::vector<double> pooled(a);
  pooled.insert(pooled.end(), b.begin(), b.end());
  std::vector<double> sorted = pooled;
  std::sort(sorted.begin(), sorted.end());
  r.exact = std::adjacent_find(sorted.begin(), sorted.end()) == sorted.end();
  const std::size_t n = pooled.size(), n1 = a.size();
  if (r.exact) {
    int total = 0, le = 0, ge = 0;
    for (unsigned mask = 0; mask < (1u << n); ++mask) {
      if (static_cast<std::size_t>(__builtin_popcount(mask)) != n1) continue;
      std::vector<double> x, y;
      for (std::size_t i = 0; i < n; ++i) (mask >> i & 1u ? x : y).push_back(pooled[i]);
      const double ui = u(x, y);
      ++total;
      le += ui <= r.U;
      ge += ui >= r.U;
    }
    r.p_less = static_cast<double>(le) / total;
    r.p_two_sided = std::min(1.0, 2.0 * std::min(le, ge) / total);
    return r;
  }
  const double m = static_cast<double>(n1 * b.size()), N = static_cast<double>(n);
  double ties = 0;
  for (std::size_t i = 0; i < n;) {
    std::size_t j = i;
    while (j < n && sorted[j] == sorted[i]) ++j;
    const double t = static_cast<double>(j - i);
    ties += t * t * t - t;
    i = j;
  }
  const double var = m / 12.0 * (N + 1.0 - ties / (N * (N - 1.0)));
  if (var <= 0) return r;
  const double sd = std::sqrt(var);
  const auto phi = [](double z) { return 0.5 * std::erfc(-z / std::sqrt(2.0)); };
  r.p_less = phi((r.U - m / 2 + 0.5) / sd);
  r.p_two_sided = std::min(1.0, 2.0 * phi(-std::max(0.0, std::abs(r.U - m / 2) - 0.5) / sd));
  return r;
}

/// Starts `TRAVEX_EXE args…` without waiting for it (fork + execv as runTravex), stdout and
/// stderr to `log`, SIGHUP/SIGINT/SIGTERM at their defaults whatever the test inherited; with
/// `own_group` in a process group of its own (as a shell starts a job).
pid_t startTravex(const std::vector<std::string>& args, const fs::path& log, bool own_group) {
  const std::string exe = TRAVEX_EXE, log_path = log.string();
  std::vector<std::string> argv_s{exe};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (own_group) ::setpgid(0, 0);
    for (int sig : {SIGHUP, SIGINT, SIGTERM}) ::signal(sig, SIG_DFL);
    sigset_t none;
    sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    const int in = ::open("/dev/null", O_RDONLY);
    const int out = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in < 0 || out < 0 || ::dup2(in, 0) < 0 || ::dup2(out, 1) < 0 || ::dup2(out, 2) < 0)
      ::_exit(126);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  if (pid > 0 && own_group) ::setpgid(pid, pid);  // either side may come first
  return pid;
}

/// The processes whose command line (arguments joined by spaces) contains `needle`.
std::vector<pid_t> processesWith(const std::string& needle) {
  std::vector<pid_t> found;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    const std::string name = e.path().filename().string();
    if (name.empty() || !std::all_of(name.begin(), name.end(), ::isdigit)) continue;
    std::string cmd = slurp(e.path() / "cmdline");
    std::replace(cmd.begin(), cmd.end(), '\0', ' ');
    if (cmd.find(needle) != std::string::npos) found.push_back(std::stoi(name));
  }
  return found;
}

/// The parent pid of `pid` (/proc/PID/stat's fourth field), -1 when it is gone.
pid_t parentOf(pid_t pid) {
  const std::string stat = slurp(fs::path("/proc") / std::to_string(pid) / "stat");
  const auto close = stat.rfind(')');
  if (close == std::string::npos) return -1;
  std::istringstream rest(stat.substr(close + 1));
  std::string state;
  pid_t ppid = -1;
  rest >> state >> ppid;
  return ppid;
}

/// Polls `done` every 20 ms for up to `seconds`; whether it became true.
bool eventually(double seconds, const std::function<bool()>& done) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  for (;;) {
    if (done()) return true;
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

/// The wait status of `pid` once it ended within `seconds`; nullopt (and it is killed) if not.
std::optional<int> waitFor(pid_t pid, double seconds) {
  int status = 0;
  if (eventually(seconds, [&] { return ::waitpid(pid, &status, WNOHANG) == pid; })) return status;
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return std::nullopt;
}

/// The running children of `parent` whose command line contains `needle`.
std::vector<pid_t> childrenWith(pid_t parent, const std::string& needle) {
  std::vector<pid_t> kids;
  for (pid_t p : processesWith(needle))
    if (parentOf(p) == parent) kids.push_back(p);
  return kids;
}

/// Kills what a failed check left running (by pid, each one this test started).
void killLeftovers(const std::string& needle) {
  for (pid_t p : processesWith(needle)) ::kill(p, SIGKILL);
}

}  // namespace

TEST_F(ExperimentCommand, ReportHoldsEveryMethodNavigatorAndTest) {
  const fs::path out = dir_ / "exp";
  const RunResult r =
      runTravex({"experiment", "--world", kTiny.string(), "--runs", "2", "--methods",
                 "proposed,greedy", "--jobs", "2", "--seed", "1", "--out", out.string()});
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(out / "report.json");
  const json rep = json::parse(in);
  EXPECT_EQ(rep["world"], "tiny");
  EXPECT_EQ(rep["runs"], 2);
  EXPECT_EQ(rep["seeds"], json::array({1, 2}));
  EXPECT_TRUE(rep["parameters"].is_object() && !rep["parameters"].empty());
  for (const char* m : {"proposed", "greedy"}) {
    expectStats(rep["exploration_time_s"][m], 2, m);
    EXPECT_EQ(rep["explorations_finished"][m], 2) << m;
  }
  const json& t = rep["tours"]["tour1"];
  for (const char* k : {"baseline", "oracle", "proposed/learned", "proposed/gait-selection",
                        "greedy/learned", "greedy/gait-selection"}) {
    ASSERT_TRUE(t.contains(k)) << k;
    expectStats(t[k]["total_s"], 2, k);
    EXPECT_EQ(t[k]["segments_s"].size(), 2u) << k;  // tiny's tour1 has three waypoints
    EXPECT_EQ(t[k]["unreached"], 0) << k;
  }
  // The oracle plans on the true costs: faster than the flat-cost baseline, and the learned
  // models of tiny's turf come close to it.
  const double oracle = t["oracle"]["total_s"]["mean"].get<double>();
  EXPECT_LT(oracle, t["baseline"]["total_s"]["mean"].get<double>());
  EXPECT_LT(t["proposed/learned"]["total_s"]["mean"].get<double>(), 1.2 * oracle);
  // Each test recomputed from the report's own values (reference below, not the code's).
  const auto values = [](const json& stats) { return stats["values"].get<std::vector<double>>(); };
  const std::vector<std::tuple<std::string, std::vector<double>, std::vector<double>>> tests = {
      {"exploration_time_s proposed vs greedy", values(rep["exploration_time_s"]["proposed"]),
       values(rep["exploration_time_s"]["greedy"])},
      {"tour1 total_s proposed/learned vs baseline", values(t["proposed/learned"]["total_s"]),
       values(t["baseline"]["total_s"])},
      {"tour1 total_s greedy/learned vs baseline", values(t["greedy/learned"]["total_s"]),
       values(t["baseline"]["total_s"])},
      {"cost_models fast ratio_error proposed vs greedy",
       values(rep["cost_models"]["proposed"]["fast"]["ratio_error"]),
       values(rep["cost_models"]["greedy"]["fast"]["ratio_error"])},
      {"cost_models tall ratio_error proposed vs greedy",
       values(rep["cost_models"]["proposed"]["tall"]["ratio_error"]),
       values(rep["cost_models"]["greedy"]["tall"]["ratio_error"])}};
  EXPECT_EQ(rep["mann_whitney"].size(), tests.size());
  for (const auto& [k, a, b] : tests) {
    ASSERT_TRUE(rep["mann_whitney"].contains(k)) << k;
    const json& mw = rep["mann_whitney"][k];
    ASSERT_EQ(a.size(), 2u) << k;
    ASSERT_EQ(b.size(), 2u) << k;
    EXPECT_EQ(mw["n"], json::array({2, 2})) << k;
    const ReferenceMannWhitney ref = referenceMannWhitney(a, b);
    EXPECT_EQ(mw["exact"].get<bool>(), ref.exact) << k;
    EXPECT_DOUBLE_EQ(mw["U"].get<double>(), ref.U) << k;
    EXPECT_NEAR(mw["p_less"].get<double>(), ref.p_less, 1e-12) << k;
    EXPECT_NEAR(mw["p_two_sided"].get<double>(), ref.p_two_sided, 1e-12) << k;
  }
  // The cost models against the world's costs: each run's evaluation/summary.json aggregated.
  for (const char* m : {"proposed", "greedy"})
    for (const char* g : {"fast", "tall"}) {
      const json& c = rep["cost_models"][m][g];
      expectStats(c["ratio_error"], 2, std::string(m) + " " + g);
      double sum = 0.0;
      for (int s = 1; s <= 2; ++s) {
        std::ifstream ev(out / "runs" / (std::string(m) + "-" + std::to_string(s)) / "explore" /
                         "evaluation" / "summary.json");
        sum += json::parse(ev)["cost"][g]["ratio_error"].get<double>();
      }
      EXPECT_NEAR(c["ratio_error"]["mean"].get<double>(), sum / 2, 1e-12) << m << " " << g;
    }
  // The cross-gait check (which gait is cheapest per terrain), aggregated the same way.
  ASSERT_TRUE(rep.contains("gait_choice"));
  for (const char* m : {"proposed", "greedy"}) {
    ASSERT_TRUE(rep["gait_choice"].contains(m)) << m;
    const json& c = rep["gait_choice"][m]["agreement"];
    expectStats(c, 2, std::string(m) + " gait_choice");
    double sum = 0.0;
    for (int s = 1; s <= 2; ++s) {
      std::ifstream ev(out / "runs" / (std::string(m) + "-" + std::to_string(s)) / "explore" /
                       "evaluation" / "summary.json");
      sum += json::parse(ev)["gait_choice"]["agreement"].get<double>();
    }
    EXPECT_NEAR(c["mean"].get<double>(), sum / 2, 1e-12) << m;
    expectStats(rep["gait_choice"][m]["agreement_cells"], 2, std::string(m) + " cells");
  }
  // tiny's fast gait: turf far above pavement, as the world has it (τ = 1).
  EXPECT_DOUBLE_EQ(rep["cost_models"]["proposed"]["fast"]["rank_agreement"]["mean"].get<double>(),
                   1.0);
  EXPECT_TRUE(rep["mann_whitney"].contains("cost_models fast ratio_error proposed vs greedy"));
  const std::string md = slurp(out / "report.md");
  EXPECT_NE(md.find("Learned cost models against the world's costs"), std::string::npos);
  EXPECT_NE(md.find("| method | gait choice agreement | cells-weighted |"), std::string::npos);
  EXPECT_NE(md.find("proposed/learned ÷ baseline"), std::string::npos);
  EXPECT_NE(md.find("proposed/learned ÷ oracle"), std::string::npos);
  // Every tour row shows each reached segment's mean ± std (the report once printed "–" there).
  for (const char* row :
       {"| baseline |", "| oracle |", "| proposed/learned |", "| greedy/learned |"}) {
    const auto at = md.find(row);
    ASSERT_NE(at, std::string::npos) << row;
    const std::string line = md.substr(at, md.find('\n', at) - at);
    EXPECT_EQ(line.find("–"), std::string::npos) << line;
  }
  EXPECT_TRUE(fs::exists(out / "runs" / "oracle-1" / "tour-tour1" / "summary.json"));
  for (const char* f : {"exploration_time.png", "tour1_total.png", "cost_model_error_fast.png",
                        "cost_model_error_tall.png"}) {
    const std::string png = slurp(out / "figures" / f);
    ASSERT_GT(png.size(), 8u) << f;
    EXPECT_EQ(png.substr(1, 3), "PNG") << f;
  }
  EXPECT_TRUE(fs::exists(out / "runs" / "proposed-2" / "explore" / "model" / "navigation.yaml"));

  // --resume keeps every finished run and redoes only a missing one: the same report. On another
  // number of threads too, which changes no result (it used to redo every run).
  const fs::path kept = out / "runs" / "proposed-1" / "explore" / "log.txt";
  const fs::path lost = out / "runs" / "oracle-2" / "tour-tour1" / "summary.json";
  travex::test::writeFile(kept, "kept\n");
  fs::remove(lost);
  const RunResult again = runTravex({"experiment", "--world", kTiny.string(), "--runs", "2",
                                     "--methods", "proposed,greedy", "--jobs", "2", "--seed", "1",
                                     "--set", "threads=2", "--resume", "--out", out.string()});
  ASSERT_EQ(again.code, 0) << again.err;
  // It says how many it kept: 16 runs (4 explorations, 2 model-free and 4 learned tours per
  // seed), all but the one whose summary is gone.
  EXPECT_NE(again.out.find("16 runs, 15 of them finished earlier and kept (--resume)"),
            std::string::npos)
      << again.out;
  EXPECT_EQ(slurp(kept), "kept\n");
  EXPECT_TRUE(fs::exists(lost));
  std::ifstream in2(out / "report.json");
  json rep2 = json::parse(in2);
  json rep1 = rep;
  for (json* r : {&rep1, &rep2}) {
    r->erase("exploration_wall_time_s");
    (*r)["parameters"].erase("threads");
  }
  EXPECT_EQ(rep1, rep2);

  // A kept run whose summary lacks a key the report needs is left out and named, not averaged
  // in as 0 s (it was), and the exit code says the report is incomplete.
  const fs::path gappy = out / "runs" / "proposed-2" / "tour-tour1-learned" / "summary.json";
  json g = json::parse(slurp(gappy));
  g.erase("total_s");
  travex::test::writeFile(gappy, g.dump());
  const RunResult gap = runTravex({"experiment", "--world", kTiny.string(), "--runs", "2",
                                   "--methods", "proposed,greedy", "--jobs", "2", "--seed", "1",
                                   "--resume", "--out", out.string()});
  EXPECT_EQ(gap.code, 1) << gap.err;
  EXPECT_NE(gap.err.find("no number 'total_s'"), std::string::npos) << gap.err;
  EXPECT_EQ(travex::test::lineCount(gap.err), 1u) << gap.err;
  std::ifstream in_gap(out / "report.json");
  expectStats(json::parse(in_gap)["tours"]["tour1"]["proposed/learned"]["total_s"], 1, "gap");

  // Under other parameters no finished run is "the same arguments": --resume redoes them all.
  // It used to keep them, and the report mixed runs of two parameter sets.
  const RunResult changed = runTravex({"experiment", "--world", kTiny.string(), "--runs", "2",
                                       "--methods", "proposed,greedy", "--jobs", "2", "--seed", "1",
                                       "--set", "cost_loss=5", "--resume", "--out", out.string()});
  ASSERT_EQ(changed.code, 0) << changed.err;
  EXPECT_NE(slurp(kept), "kept\n");
  std::ifstream in3(out / "runs" / "oracle-2" / "tour-tour1" / "summary.json");
  EXPECT_EQ(json::parse(in3)["parameters"]["cost_loss"].get<double>(), 5.0);
  std::ifstream in4(out / "report.json");
  EXPECT_EQ(json::parse(in4)["parameters"]["cost_loss"].get<double>(), 5.0);
}

TEST_F(ExperimentCommand, BadInputIsExitTwoWithOneLine) {
  const RunResult a = runTravex(
      {"experiment", "--world", (dir_ / "none").string(), "--out", (dir_ / "a").string()});
  EXPECT_EQ(a.code, 2);
  EXPECT_NE(a.err.find("none"), std::string::npos) << a.err;
  EXPECT_EQ(travex::test::lineCount(a.err), 1u) << a.err;
  const RunResult b = runTravex({"experiment", "--world", kTiny.string(), "--methods", "sideways",
                                 "--out", (dir_ / "b").string()});
  EXPECT_EQ(b.code, 2);
  EXPECT_NE(b.err.find("--methods"), std::string::npos) << b.err;
  EXPECT_EQ(travex::test::lineCount(b.err), 1u) << b.err;
  EXPECT_FALSE(fs::exists(dir_ / "b" / "report.json"));

  // What every child run would refuse is refused before --out is made and any run starts: a
  // broken world, an unknown tour, a bad --max-time or count. Before, the children failed one
  // by one and the report held zeros, with exit 0.
  const fs::path broken = dir_ / "broken";
  fs::create_directories(broken);
  for (const auto& e : fs::directory_iterator(kTiny))
    fs::copy(e.path(), broken / e.path().filename());
  {
    std::string yaml = slurp(broken / "world.yaml");
    const auto at = yaml.find("resolution:");
    ASSERT_NE(at, std::string::npos);
    yaml.replace(at, yaml.find('\n', at) - at, "resolution: -4");
    std::ofstream(broken / "world.yaml") << yaml;
  }
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"--world", broken.string()}, "resolution"},
      {{"--world", kTiny.string(), "--tours", "nope"}, "--tours"},
      {{"--world", kTiny.string(), "--max-time", "-5"}, "--max-time"},
      // strtod reads it as 16 s; --set max_time=0x10 was refused already.
      {{"--world", kTiny.string(), "--max-time", "0x10"}, "--max-time: must be a decimal"},
      {{"--world", kTiny.string(), "--runs", "0"}, "--runs"},
      {{"--world", kTiny.string(), "--jobs", "0"}, "--jobs"},
      {{"--world", kTiny.string(), "--seed", "18446744073709551615", "--runs", "2"}, "--seed"},
      // 25000 x 20000 cells: every exploration would be refused (or run out of memory).
      {{"--world", kTiny.string(), "--set", "cell_size=1e-4"}, "cell_size"}};
  expectRefusedBeforeAnyRun({"experiment", "--methods", "proposed"}, cases, dir_ / "c");
}

TEST_F(ExperimentCommand, AFailedRunMakesTheExitCodeOneAndTheReportKeepsTheRest) {
  // Inputs pass the checks; then one child run cannot write its folder (a file is in the way).
  const fs::path out = dir_ / "exp";
  fs::create_directories(out / "runs" / "oracle-1");
  travex::test::writeFile(out / "runs" / "oracle-1" / "tour-tour1", "in the way\n");
  const RunResult r = runTravex({"experiment", "--world", kTiny.string(), "--runs", "1",
                                 "--methods", "proposed", "--jobs", "2", "--out", out.string()});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("1 runs failed"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("cannot create folder"), std::string::npos) << r.err;
  EXPECT_EQ(travex::test::lineCount(r.err), 1u) << r.err;
  std::ifstream in(out / "report.json");
  ASSERT_TRUE(in) << "the report is still written";
  const json rep = json::parse(in);
  expectStats(rep["exploration_time_s"]["proposed"], 1, "proposed");
  expectStats(rep["tours"]["tour1"]["proposed/learned"]["total_s"], 1, "learned");
  expectStats(rep["tours"]["tour1"]["oracle"]["total_s"], 0, "oracle");
}

namespace {
/// The last line of the progress bar `label` in `err` (its updates are separated by '\r').
std::string lastProgressLine(const std::string& err, const std::string& label) {
  const auto at = err.rfind("\r" + label + ": ");
  if (at == std::string::npos) return "";
  const auto end = err.find('\n', at);
  return err.substr(at + 1, end == std::string::npos ? std::string::npos : end - at - 1);
}
}  // namespace

TEST_F(ExperimentCommand, AFailedRunEndsTheProgressWithoutDone) {
  // As above, with --progress: the bar ended "experiment runs: done" before the line saying that
  // a run failed; it now says how many of the runs finished.
  const fs::path out = dir_ / "progress";
  fs::create_directories(out / "runs" / "oracle-1");
  travex::test::writeFile(out / "runs" / "oracle-1" / "tour-tour1", "in the way\n");
  const RunResult r =
      runTravex({"experiment", "--world", kTiny.string(), "--runs", "1", "--methods", "proposed",
                 "--jobs", "2", "--progress", "--out", out.string()});
  EXPECT_EQ(r.code, 1) << r.err;
  const std::string last = lastProgressLine(r.err, "experiment runs");
  EXPECT_EQ(last.find("done"), std::string::npos) << r.err;
  EXPECT_EQ(last.rfind("experiment runs: 4 of 5 finished, 1 failed or skipped", 0), 0u) << r.err;
  EXPECT_NE(r.err.find("experiment: 1 runs failed"), std::string::npos) << r.err;
}

TEST_F(ExperimentCommand, ASkippedOrFailedRunReportsNothingLeftFromAnEarlierExperiment) {
  // An earlier experiment in the same --out left a tour summary; this time the exploration that
  // tour needs fails (a file is in the way of its folder), so the tour is skipped. Its old
  // summary.json (here a made-up 9999 s) used to enter the report as this experiment's result.
  const fs::path out = dir_ / "stale";
  const fs::path run = out / "runs" / "proposed-1";
  fs::create_directories(run / "tour-tour1-learned");
  travex::test::writeFile(run / "explore", "in the way\n");
  travex::test::writeFile(run / "tour-tour1-learned" / "summary.json",
                          R"({"reached": true, "total_s": 9999, "segments_s": [9999]})");
  const RunResult r = runTravex({"experiment", "--world", kTiny.string(), "--runs", "1",
                                 "--methods", "proposed", "--jobs", "2", "--out", out.string()});
  EXPECT_EQ(r.code, 1) << r.err;
  std::ifstream in(out / "report.json");
  ASSERT_TRUE(in) << "the report is still written";
  const json rep = json::parse(in);
  expectStats(rep["exploration_time_s"]["proposed"], 0, "proposed");
  expectStats(rep["tours"]["tour1"]["proposed/learned"]["total_s"], 0, "learned");
  expectStats(rep["tours"]["tour1"]["baseline"]["total_s"], 1, "baseline");
  // The experiment's own summary.json: what ran, how much failed, the effective parameters.
  std::ifstream sin(out / "summary.json");
  ASSERT_TRUE(sin);
  const json sum = json::parse(sin);
  EXPECT_EQ(sum["world"], rep["world"]);
  EXPECT_GE(sum["jobs_failed"].get<int>(), 3);  // the exploration and its two tours
  EXPECT_EQ(sum["parameters"], rep["parameters"]);
  EXPECT_TRUE(sum["parameters"].contains("cost_loss"));
}

TEST_F(ExperimentCommand, ResumeRedoesTheToursOfARedoneExplorationAndKeepsNoOtherWorldsRuns) {
  // One exploration (spatial-only, seed 1) and tour1 with four navigators: 5 runs.
  const fs::path out = dir_ / "resume";
  const auto experiment = [&](const fs::path& world, const std::string& max_time) {
    return runTravex({"experiment", "--world", world.string(), "--runs", "1", "--methods",
                      "spatial-only", "--tours", "tour1", "--max-time", max_time, "--resume",
                      "--out", out.string()});
  };
  const RunResult first = experiment(kTiny, "20");
  ASSERT_EQ(first.code, 0) << first.err;
  EXPECT_NE(first.out.find("5 runs, 0 of them finished earlier"), std::string::npos) << first.out;
  // Another --max-time redoes the exploration, so its learned tours drive another model: they
  // were kept (their own parameters take no --max-time), and the report showed the old model's
  // times beside the new exploration. The model-free tours are the same runs and kept.
  const fs::path learned = out / "runs" / "spatial-only-1" / "tour-tour1-learned" / "log.txt";
  travex::test::writeFile(learned, "kept\n");
  const RunResult shorter = experiment(kTiny, "5");
  ASSERT_EQ(shorter.code, 0) << shorter.err;
  EXPECT_NE(shorter.out.find("5 runs, 2 of them finished earlier and kept"), std::string::npos)
      << shorter.out;
  EXPECT_NE(slurp(learned), "kept\n");
  // Another world with the same resolution, footprint, sensor and gaits gives the same
  // parameters: all five runs of tiny were kept as the other world's.
  const fs::path other = dir_ / "other";
  fs::create_directories(other);
  for (const auto& e : fs::directory_iterator(kTiny))
    fs::copy(e.path(), other / e.path().filename());
  std::string yaml = slurp(other / "world.yaml");
  const auto at = yaml.find("name: tiny\n");
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, 11, "name: other\n");
  travex::test::writeFile(other / "world.yaml", yaml);
  const RunResult moved = experiment(other, "5");
  ASSERT_EQ(moved.code, 0) << moved.err;
  EXPECT_NE(moved.out.find("5 runs, 0 of them finished earlier"), std::string::npos) << moved.out;
  std::ifstream in(out / "runs" / "baseline-1" / "tour-tour1" / "summary.json");
  EXPECT_EQ(json::parse(in)["world"], "other");
  // The same world edited (the turf slower for the tall gait) keeps its name and parameters: its
  // runs were kept, and the report showed the old world's times as the edited one's.
  const auto turf = yaml.find("speed: {fast: 0.03, tall: 0.8}");
  ASSERT_NE(turf, std::string::npos);
  yaml.replace(turf, 30, "speed: {fast: 0.03, tall: 0.4}");
  travex::test::writeFile(other / "world.yaml", yaml);
  const RunResult edited = experiment(other, "5");
  ASSERT_EQ(edited.code, 0) << edited.err;
  EXPECT_NE(edited.out.find("5 runs, 0 of them finished earlier"), std::string::npos) << edited.out;
  // Unchanged, the same world keeps all five.
  const RunResult again = experiment(other, "5");
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_NE(again.out.find("5 runs, 5 of them finished earlier and kept"), std::string::npos)
      << again.out;
}

TEST_F(ExperimentCommand, ATourOrGaitNameWithASlashIsExitTwoAndNothingIsWrittenOutsideOut) {
  // Names become parts of file names: a tour "../../x" put runs under runs/x and
  // figures/../../x_total.png beside --out (and a run's fresh-folder step removes that folder
  // first); a gait "t/a" made sub-folders of figures/ and model/.
  const std::string yaml = slurp(kTiny / "world.yaml");
  const std::vector<std::pair<std::string, std::string>> edits{{"  tour1: ", "  \"../../x\": "},
                                                               {"name: tall,", "name: \"t/a\","}};
  int k = 0;
  for (const auto& [from, to] : edits) {
    const fs::path box = dir_ / ("box" + std::to_string(k++)), world = box / "w";
    fs::create_directories(world);
    for (const auto& e : fs::directory_iterator(kTiny))
      fs::copy(e.path(), world / e.path().filename());
    std::string edited = yaml;
    const auto at = edited.find(from);
    ASSERT_NE(at, std::string::npos) << from;
    edited.replace(at, from.size(), to);
    if (from.rfind("name: tall", 0) == 0)  // the terrains' speeds name the gait too
      for (auto p = edited.find("tall: "); p != std::string::npos; p = edited.find("tall: ", p))
        edited.replace(p, 4, "\"t/a\"");
    travex::test::writeFile(world / "world.yaml", edited);
    const fs::path out = box / "a" / "b" / "out";
    const RunResult r =
        runTravex({"experiment", "--world", world.string(), "--runs", "1", "--methods",
                   "spatial-only", "--max-time", "5", "--out", out.string()});
    EXPECT_EQ(r.code, 2) << to << ": " << r.err;
    EXPECT_NE(r.err.find("holds a '/'"), std::string::npos) << r.err;
    EXPECT_EQ(travex::test::lineCount(r.err), 1u) << r.err;
    EXPECT_FALSE(fs::exists(box / "a")) << to;
  }
}

TEST_F(ExperimentCommand, EveryRunUsesTheConfigTheExperimentReadOnce) {
  // --config from a stream (here /dev/stdin; --config <(...) alike) is read once by the
  // experiment. It was passed on as a path, so every run read it again and found it empty:
  // report.json recorded cost_loss 3 while the runs used 10.
  const fs::path cfg = dir_ / "cfg.yaml", out = dir_ / "stdin";
  travex::test::writeFile(cfg, "cost_loss: 3\n");
  const std::string cmd = "'" + std::string(TRAVEX_EXE) + "' experiment --world '" +
                          kTiny.string() +
                          "' --runs 1 --methods spatial-only --max-time 5 --config /dev/stdin "
                          "--set hist_radius=0.3 --out '" +
                          out.string() + "' < '" + cfg.string() + "' > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << cmd;
  for (const char* f : {"report.json", "runs/spatial-only-1/explore/summary.json",
                        "runs/baseline-1/tour-tour1/summary.json",
                        "runs/spatial-only-1/tour-tour1-learned/summary.json"}) {
    const json j = json::parse(slurp(out / f));
    EXPECT_EQ(j["parameters"]["cost_loss"].get<double>(), 3.0) << f;
    EXPECT_EQ(j["parameters"]["hist_radius"].get<double>(), 0.3) << f;
  }
}

TEST_F(ExperimentCommand, RepeatedMethodOrTourIsExitTwoBeforeAnyRun) {
  // A name given twice ran the same runs twice into the same folders and listed the row twice.
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases{
      {{"--methods", "proposed,greedy,proposed"}, "--methods: 'proposed'"},
      {{"--methods", "proposed", "--tours", "tour1,tour1"}, "--tours: 'tour1'"},
      // A --tours naming no tour ran every tour of the world; --methods so was refused already.
      {{"--methods", "proposed", "--tours", ","}, "--tours: no tour given"},
      {{"--methods", "proposed", "--tours", ""}, "--tours: no tour given"},
      {{"--methods", ","}, "--methods: no method given"}};
  expectRefusedBeforeAnyRun({"experiment", "--world", kTiny.string(), "--runs", "1"}, cases,
                            dir_ / "r");
}

/// Starts an experiment, sends `sig` once its first run is running (to the experiment alone, or
/// to its process group as Ctrl-C does), and checks that it stops its runs, waits for them and
/// dies of `sig`. Sent to the experiment alone, SIGTERM and SIGINT used to leave its runs going
/// on as orphans. With `progress` (--progress), also that the bar's last line says it stopped.
void expectStopsOn(const fs::path& dir, int sig, bool to_group, bool progress = false) {
  const std::string name =
      std::to_string(sig) + (to_group ? "-group" : "") + (progress ? "-progress" : "");
  const fs::path out = dir / ("stop-" + name), log = dir / ("log-" + name + ".txt");
  const std::string needle = "--out " + out.string();
  std::vector<std::string> args{"experiment", "--world",  kTiny.string(), "--runs", "2",
                                "--methods",  "proposed", "--seed",       "1",      "--jobs",
                                "2",          "--out",    out.string()};
  if (progress) args.push_back("--progress");
  const pid_t pid = startTravex(args, log, to_group);
  ASSERT_GT(pid, 0);
  const bool running =
      eventually(60, [&] { return !childrenWith(pid, needle + "/runs/").empty(); });
  if (!running) killLeftovers(needle);
  ASSERT_TRUE(running) << "no run of the experiment started";
  ASSERT_EQ(::kill(to_group ? -pid : pid, sig), 0);
  const std::optional<int> status = waitFor(pid, 30);
  // Checked at once: the experiment waits for its runs before it dies, so none may be left
  // (an orphaned exploration of tiny ends by itself a few seconds later).
  const std::vector<pid_t> left = processesWith(needle);
  killLeftovers(needle);
  ASSERT_TRUE(status) << "the experiment did not end within 30 s of signal " << sig;
  EXPECT_TRUE(WIFSIGNALED(*status) && WTERMSIG(*status) == sig)
      << "signal " << sig << ": wait status " << *status;
  EXPECT_TRUE(left.empty()) << left.size() << " processes with '" << needle
                            << "' left running after the experiment ended";
  // The run it stopped says so in its log.
  std::string logs;
  for (const char* run : {"proposed-1", "proposed-2"})
    logs += slurp(out / "runs" / run / "explore" / "log.txt");
  EXPECT_NE(logs.find("this run was killed by signal " + std::to_string(sig)), std::string::npos)
      << logs;
  if (!progress) return;
  // The bar's last line says the experiment stopped, before the line saying by what.
  const std::string err = slurp(log);
  const std::string last = lastProgressLine(err, "experiment runs");
  EXPECT_EQ(last.find("done"), std::string::npos) << err;
  EXPECT_EQ(last.rfind("experiment runs: stopped, ", 0), 0u) << err;
  EXPECT_LT(err.find(last), err.find("travex experiment: stopped by signal")) << err;
}

TEST_F(ExperimentCommand, AStoppedExperimentEndsTheProgressWithStopped) {
  // With --progress, the bar's line was left at its last percentage (which counts the killed runs
  // as ended) before the stop line; it now ends with "stopped" and the count that finished.
  expectStopsOn(dir_, SIGTERM, false, true);
}

TEST_F(ExperimentCommand, SigtermToTheExperimentAloneStopsItsRuns) {
  expectStopsOn(dir_, SIGTERM, false);
}

TEST_F(ExperimentCommand, SigintToTheExperimentAloneStopsItsRuns) {
  expectStopsOn(dir_, SIGINT, false);
}

TEST_F(ExperimentCommand, SigintToItsProcessGroupStopsItsRuns) {
  // Ctrl-C: the runs get the signal too, and the experiment still dies of it.
  expectStopsOn(dir_, SIGINT, true);
}

TEST_F(ExperimentCommand, AKilledRunSaysSoInItsLog) {
  // One run killed from outside: the experiment goes on with the others, exits 1, and the
  // run's log says what ended it (it was empty).
  const fs::path out = dir_ / "killed";
  const std::string needle = "--out " + (out / "runs" / "proposed-1" / "explore").string();
  const pid_t pid = startTravex({"experiment", "--world", kTiny.string(), "--runs", "1",
                                 "--methods", "proposed", "--jobs", "1", "--out", out.string()},
                                dir_ / "log.txt", false);
  ASSERT_GT(pid, 0);
  std::vector<pid_t> run;
  const bool running = eventually(60, [&] { return !(run = childrenWith(pid, needle)).empty(); });
  if (!running) killLeftovers(out.string());
  ASSERT_TRUE(running) << "the exploration did not start";
  ASSERT_EQ(::kill(run.front(), SIGKILL), 0);
  const std::optional<int> status = waitFor(pid, 300);
  killLeftovers(out.string());
  ASSERT_TRUE(status) << "the experiment did not end";
  ASSERT_TRUE(WIFEXITED(*status)) << *status;
  EXPECT_EQ(WEXITSTATUS(*status), 1);
  const std::string err = slurp(dir_ / "log.txt");
  EXPECT_NE(err.find("runs failed"), std::string::npos) << err;
  const std::string log = slurp(out / "runs" / "proposed-1" / "explore" / "log.txt");
  EXPECT_NE(log.find("travex experiment: this run was killed by signal 9 (SIGKILL)"),
            std::string::npos)
      << log;
  // The model-free tours did not depend on it and are in the report.
  std::ifstream in(out / "report.json");
  ASSERT_TRUE(in);
  expectStats(json::parse(in)["tours"]["tour1"]["baseline"]["total_s"], 1, "baseline");
}
