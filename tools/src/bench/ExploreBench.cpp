// travex bench explore: how long one step of the explorer takes, for a robot's on-board loop.
// On a real robot Explorer::step() runs once per 20 Hz control period (RobotInterface::advance
// waits for the next tick), so a step longer than the 50 ms period delays the next path update
// (the robot's own walking controller goes on meanwhile). The baseline is that period.
// Measured: the wall time of every step of one proposed exploration (seed 1, the CLI's
// parameters) of courtyard-small and, without --quick, courtyard-large; the simulated sensor's
// ray casting is included (a real robot's driver would convert its camera's frame instead).
// When this process may use more than one CPU the same exploration runs again with a worker on
// each (the `threads` parameter at 0), against the one-worker run; and its first 90 simulated
// seconds with the spatial identification on a background thread (`round_latency` 1 s), paced
// in real time, against the same seconds with the identification inside the step.
// Per-step latencies are a distribution, which Google Benchmark's mean cannot give: each step
// is timed with the steady clock.

#include <algorithm>
#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "Bench.hpp"
#include "Common.hpp"
#include "Datasets.hpp"
#include "WorldParams.hpp"
#include "travex/core/Format.hpp"
#include "travex/core/Parallel.hpp"
#include "travex/robot/Explorer.hpp"
#include "travex/robot/World.hpp"

namespace travex::tools {
namespace {

/// Every step's wall time [ms] of one exploration of `name` with `threads` workers.
struct StepTimes {
  std::vector<double> sorted_ms;
  Seconds simulated = 0.0;
  int late_rounds = 0;
  [[nodiscard]] double quantile(double f) const {
    return sorted_ms[static_cast<std::size_t>(f * static_cast<double>(sorted_ms.size() - 1))];
  }
};

/// With `real_time` > 0 the exploration stops after that many simulated seconds, and with
/// `paced` each step starts on a 50 ms wall-clock tick, as a robot's loop would (a step that
/// overruns its period starts the next one at once): only then does a background round have the
/// wall time its latency promises.
StepTimes timeSteps(const std::string& name, int threads, Seconds round_latency = 0.0,
                    Seconds real_time = 0.0, bool paced = false) {
  // The world and parameters exactly as `travex explore --world` resolves them.
  auto [world, p] =
      loadWorldWithParameters(findDataset("worlds/" + name).string(), CommonOptions{});
  p.set("threads", threads);
  p.set("round_latency", round_latency);
  robot::Explorer e(
      world, p, robot::ExplorerOptions::fromParameters(p, robot::ExplorationMethod::Proposed), 1);
  StepTimes t;
  const auto period = std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(robot::RobotInterface::kControlPeriod));
  auto tick = std::chrono::steady_clock::now();
  for (bool more = true; more && (real_time <= 0.0 || e.now() < real_time);) {
    if (paced) {
      std::this_thread::sleep_until(tick);
      tick = std::max(tick + period, std::chrono::steady_clock::now());
    }
    const auto t0 = std::chrono::steady_clock::now();
    more = e.step();
    t.sorted_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.sorted_ms.begin(), t.sorted_ms.end());
  t.simulated = e.result().exploration_time > 0.0 ? e.result().exploration_time : e.now();
  t.late_rounds = e.lateRounds();
  return t;
}

/// One worker against the control period; with more usable CPUs, the same exploration with a
/// worker on each against the one-worker run (the slow modules' rounds: spatial information gain,
/// GTSP distance matrix). The run is the same on any number of workers.
std::vector<BenchResult> exploreLatency(const std::string& name) {
  const double period_ms = 1000.0 * robot::RobotInterface::kControlPeriod;
  const StepTimes one = timeSteps(name, 1);
  const auto over = [&](const StepTimes& t) {
    return static_cast<double>(std::count_if(t.sorted_ms.begin(), t.sorted_ms.end(),
                                             [&](double v) { return v > period_ms; }));
  };
  const std::string run = name + " (" + formatNumber(one.simulated, 5) + " s simulated, " +
                          std::to_string(one.sorted_ms.size()) + " steps)";
  const std::vector<std::pair<std::string, double>> quantiles{
      {"median", 0.5}, {"p99", 0.99}, {"p99.9", 0.999}, {"max", 1.0}};
  std::vector<BenchResult> rows;
  for (const auto& [label, f] : quantiles)
    rows.push_back({name + " explorer step, " + label, one.quantile(f), "ms", "control period",
                    period_ms, run});
  const double n = static_cast<double>(one.sorted_ms.size());
  rows.push_back({name + " steps longer than the control period", 100.0 * over(one) / n, "%", "",
                  0.0, formatNumber(over(one)) + " of " + std::to_string(one.sorted_ms.size())});
  // The spatial identification on a background thread (round_latency 1 s), in real time: the
  // first kPaced simulated seconds at 20 steps a wall second, against the same seconds with the
  // rounds inside the step (the runs differ once the first goals arrive 1 s later).
  constexpr Seconds kPaced = 90.0;
  const StepTimes inside = timeSteps(name, 1, 0.0, kPaced);
  const StepTimes background = timeSteps(name, 1, 1.0, kPaced, true);
  const std::string paced = "first " + formatNumber(kPaced) +
                            " s in real time, round_latency 1 s, " +
                            std::to_string(background.late_rounds) + " rounds late";
  for (const auto& [label, f] : quantiles)
    if (f > 0.5)
      rows.push_back({name + " explorer step, " + label + ", spatial round in the background",
                      background.quantile(f), "ms", "inside the step", inside.quantile(f), paced});
  const auto share = [&](const StepTimes& t) {
    return 100.0 * over(t) / static_cast<double>(t.sorted_ms.size());
  };
  rows.push_back({name + " steps longer than the control period, spatial round in the background",
                  share(background), "%", "inside the step", share(inside),
                  formatNumber(over(background)) + " of " +
                      std::to_string(background.sorted_ms.size()) + " against " +
                      formatNumber(over(inside)) + " of " +
                      std::to_string(inside.sorted_ms.size())});
  const int hw = resolveThreads(0);
  if (hw < 2) return rows;
  const StepTimes all = timeSteps(name, hw);
  const std::string same =
      all.simulated == one.simulated && all.sorted_ms.size() == one.sorted_ms.size()
          ? "the same run"
          : "A DIFFERENT RUN (a bug: the run must not depend on threads)";
  const std::string workers = std::to_string(hw) + " workers";
  for (const auto& [label, f] : quantiles)
    if (f > 0.5)
      rows.push_back({name + " explorer step, " + label + ", " + workers, all.quantile(f), "ms",
                      "one worker", one.quantile(f), same});
  rows.push_back({name + " steps longer than the control period, " + workers, 100.0 * over(all) / n,
                  "%", "one worker", 100.0 * over(one) / n,
                  formatNumber(over(all)) + " of " + std::to_string(all.sorted_ms.size())});
  return rows;
}

std::vector<BenchResult> runExploreBench(const BenchContext& ctx) {
  std::vector<BenchResult> rows = exploreLatency("courtyard-small");
  if (!ctx.quick) {
    const auto large = exploreLatency("courtyard-large");
    rows.insert(rows.end(), large.begin(), large.end());
  }
  return rows;
}

}  // namespace
}  // namespace travex::tools

TRAVEX_REGISTER_BENCH(Explore, "explore",
                      "explorer step latency (median, p99, max per 20 Hz step) vs the 50 ms "
                      "control period, for an on-board loop",
                      ::travex::tools::runExploreBench)
