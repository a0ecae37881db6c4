// travex bench explore: how long one step of the explorer takes, for a robot's on-board loop.
// On a real robot Explorer::step() runs once per 20 Hz control period (RobotInterface::advance
// waits for the next tick), so a step longer than the 50 ms period delays the next path update
// (the robot's own walking controller goes on meanwhile). The baseline is that period.
// Measured: the wall time of every step of one proposed exploration (seed 1, the CLI's
// parameters) of courtyard-small and, without --quick, courtyard-large; the simulated sensor's
// ray casting is included (a real robot's driver would convert its camera's frame instead).
// Per-step latencies are a distribution, which Google Benchmark's mean cannot give: each step
// is timed with the steady clock.

#include <algorithm>
#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "Bench.hpp"
#include "Common.hpp"
#include "WorldParams.hpp"
#include "travex/core/Format.hpp"
#include "travex/robot/Explorer.hpp"
#include "travex/robot/World.hpp"

namespace travex::tools {
namespace {

std::vector<BenchResult> exploreLatency(const BenchContext& ctx, const std::string& name) {
  // The world and parameters exactly as `travex explore --world` resolves them.
  const auto [world, p] =
      loadWorldWithParameters(ctx.source_dir + "/datasets/worlds/" + name, CommonOptions{});
  robot::Explorer e(
      world, p, robot::ExplorerOptions::fromParameters(p, robot::ExplorationMethod::Proposed), 1);
  std::vector<double> ms;
  for (bool more = true; more;) {
    const auto t0 = std::chrono::steady_clock::now();
    more = e.step();
    ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  std::vector<double> sorted = ms;
  std::sort(sorted.begin(), sorted.end());
  const auto quantile = [&](double f) {
    return sorted[static_cast<std::size_t>(f * static_cast<double>(sorted.size() - 1))];
  };
  const double period_ms = 1000.0 * robot::RobotInterface::kControlPeriod;
  const auto over = static_cast<double>(
      std::count_if(ms.begin(), ms.end(), [&](double v) { return v > period_ms; }));
  const std::string run = name + " (" + formatNumber(e.result().exploration_time, 5) +
                          " s simulated, " + std::to_string(ms.size()) + " steps)";
  std::vector<BenchResult> rows;
  for (const auto& [label, f] : std::vector<std::pair<std::string, double>>{
           {"median", 0.5}, {"p99", 0.99}, {"p99.9", 0.999}, {"max", 1.0}})
    rows.push_back(
        {name + " explorer step, " + label, quantile(f), "ms", "control period", period_ms, run});
  rows.push_back({name + " steps longer than the control period", 100.0 * over / ms.size(), "%", "",
                  0.0, formatNumber(over) + " of " + std::to_string(ms.size())});
  return rows;
}

std::vector<BenchResult> runExploreBench(const BenchContext& ctx) {
  std::vector<BenchResult> rows = exploreLatency(ctx, "courtyard-small");
  if (!ctx.quick) {
    const auto large = exploreLatency(ctx, "courtyard-large");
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
