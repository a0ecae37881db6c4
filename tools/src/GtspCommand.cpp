// travex gtsp FILE [--time-limit S] [--iterations N] [--seed N]: solves a GTSPLIB instance and
// prints one JSON object on stdout (cli.md). Writes nothing unless --out is given explicitly, then
// DIR/summary.json (the same object plus the effective parameters).

#include <chrono>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "Command.hpp"
#include "Common.hpp"
#include "travex/core/Error.hpp"
#include "travex/core/Format.hpp"
#include "travex/planning/GtspSolver.hpp"

namespace travex::tools {
namespace {

class GtspCommand : public Command {
 public:
  std::string name() const override { return "gtsp"; }
  std::string description() const override {
    return "Solve a GTSP instance (GTSPLIB format) and print one JSON object";
  }
  void configure(CLI::App& app) override {
    app.add_option("FILE", file_, "GTSPLIB instance (TYPE GTSP/AGTSP, EUC_2D or EXPLICIT)")
        ->required();
    time_opt_ = app.add_option("--time-limit", time_limit_,
                               "wall-clock cap [s], > 0; only a cap (default: the parameter "
                               "gtsp_time_limit, whose 0 means none)")
                    ->check(decimalNumber());
    // Counts up to gtsp_iterations' own bound; CLI11 alone saturated "99999999999999999999" to
    // 2^63 - 1 iterations, which never end.
    iter_opt_ = app.add_option("--iterations", iterations_,
                               "search iterations, ≥ 1, reproducible for a seed (default: the "
                               "parameter gtsp_iterations, whose 0 means the solver's own rule)")
                    ->check(unsignedInteger(1, 1000000000));
    app.add_option("--method", method_,
                   "auto (exact DP up to gtsp_exact_max_sets sets, else alns) | alns | exact | "
                   "greedy (the paper's myopic baseline)");
    app.add_option("--trials", trials_, "cold starts of alns (default: automatic)")
        ->check(unsignedInteger(0, 100000));
    opts_.add(app, ".", true);
    out_opt_ = app.get_option("--out");
  }
  int run() override {
    const Parameters params = opts_.resolve();
    planning::GtspSolverOptions o = planning::GtspSolverOptions::fromParameters(params);
    if (time_opt_->count() > 0) {
      if (!(time_limit_ > 0.0) || !std::isfinite(time_limit_))
        throw InvalidConfig("--time-limit: must be a positive number of seconds, got " +
                            formatNumber(time_limit_));
      o.time_limit_s = time_limit_;
    }
    if (iter_opt_->count() > 0) {
      if (iterations_ < 1)
        throw InvalidConfig("--iterations: must be ≥ 1, got " + std::to_string(iterations_));
      o.iterations = iterations_;
    }
    if (trials_ < 0) throw InvalidConfig("--trials: must be ≥ 0");
    o.trials = trials_;
    o.method = planning::parseGtspMethod(method_, "--method");
    o.seed = opts_.seed;

    const auto t_read = std::chrono::steady_clock::now();
    const planning::GtspInstance inst = planning::readGtsplib(file_);
    const auto t0 = std::chrono::steady_clock::now();
    planning::GtspSolution sol;
    try {
      sol = planning::GtspSolver().solve(inst, o);
    } catch (const InvalidConfig& e) {
      // The exact solver's set limit is the flag's doing: name it.
      if (o.method != planning::GtspMethod::Exact) throw;
      throw InvalidConfig(std::string("--method exact: ") + e.what() +
                          " (--method auto or alns solves it)");
    }
    const auto t1 = std::chrono::steady_clock::now();

    nlohmann::json j;
    j["name"] = inst.name();
    if (inst.integral() && std::abs(sol.cost) < 9.0e15)
      j["cost"] = static_cast<long long>(std::llround(sol.cost));
    else
      j["cost"] = sol.cost;
    nlohmann::json tour = nlohmann::json::array();
    for (int v : sol.tour) tour.push_back(v + 1);
    j["tour"] = tour;
    j["time_s"] = std::chrono::duration<double>(t1 - t0).count();
    j["sets"] = inst.setCount();
    j["nodes"] = inst.nodeCount();
    j["read_time_s"] = std::chrono::duration<double>(t0 - t_read).count();
    j["method"] = planning::gtspMethodName(sol.method);
    j["optimal"] = sol.optimal;
    j["iterations"] = sol.iterations;
    j["trials"] = sol.trials;
    j["seed"] = opts_.seed;
    j["stopped_by_time"] = sol.stopped_by_time;
    j["file"] = file_;
    if (out_opt_->count() > 0) writeSummary(opts_.outDir(), j, params);
    std::cout << j.dump() << std::endl;
    return 0;
  }

 private:
  std::string file_;
  double time_limit_ = 0.0;
  std::int64_t iterations_ = 0;
  int trials_ = 0;
  std::string method_ = "auto";
  CLI::Option* time_opt_ = nullptr;
  CLI::Option* iter_opt_ = nullptr;
  CLI::Option* out_opt_ = nullptr;
  CommonOptions opts_;
};

}  // namespace
}  // namespace travex::tools

using travex::tools::GtspCommand;
TRAVEX_REGISTER_COMMAND(GtspCommand)
