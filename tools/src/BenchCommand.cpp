// travex bench NAME [--json]: component throughput against a same-run baseline.

#include <benchmark/benchmark.h>
#include <sys/utsname.h>

#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "Bench.hpp"
#include "Command.hpp"
#include "Common.hpp"
#include "travex/core/Error.hpp"

namespace travex::tools {

namespace {

/// Collects the real time per iteration of the single benchmark that is run.
class CaptureReporter : public benchmark::BenchmarkReporter {
 public:
  bool ReportContext(const Context&) override { return true; }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const auto& r : runs)
      if (r.iterations > 0) seconds = r.real_accumulated_time / static_cast<double>(r.iterations);
  }
  double seconds = 0.0;
};

std::string machineDescription() {
  std::string cpu;
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("model name", 0) == 0) {
      cpu = line.substr(line.find(':') + 2);
      break;
    }
  utsname u{};
  uname(&u);
  return cpu + ", " + std::to_string(std::thread::hardware_concurrency()) + " cores, " + u.sysname +
         " " + u.release;
}

}  // namespace

double measureSeconds(const std::string& name, const std::function<void()>& fn, double min_time_s) {
  benchmark::ClearRegisteredBenchmarks();
  benchmark::RegisterBenchmark(name.c_str(),
                               [&fn](benchmark::State& st) {
                                 for (auto _ : st) fn();
                               })
      ->MinTime(min_time_s)
      ->UseRealTime();
  CaptureReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::ClearRegisteredBenchmarks();
  return reporter.seconds;
}

namespace {

class BenchCommand : public Command {
 public:
  std::string name() const override { return "bench"; }
  std::string description() const override {
    return "Measure a component's throughput against a baseline in the same run (for people, not "
           "CI)";
  }
  void configure(CLI::App& app) override {
    app.add_option("NAME", bench_, "benchmark to run (--list names them)");
    app.add_flag("--list", list_, "list the benchmarks");
    app.add_flag("--json", json_, "print one JSON object");
    app.add_flag("--quick", quick_, "fewer repetitions and instances");
    opts_.add(app, ".", false);
    out_opt_ = app.get_option("--out");
  }
  int run() override {
    // The benchmarks fix their own settings; the shared flags are still checked (an unknown name
    // or profile is an error), and an explicit --out records the results in summary.json.
    const Parameters params = opts_.resolve();
    auto& reg = benchRegistry();
    // Without a name it is an error and prints nothing else: with --json, stdout holds JSON.
    if (!list_ && bench_.empty())
      throw InvalidConfig("NAME: give a benchmark name (travex bench --list)");
    if (list_) {
      for (const auto& b : reg)
        std::cout << std::left << std::setw(12) << b.name << b.description << "\n";
      return 0;
    }
    const BenchSpec* spec = nullptr;
    for (const auto& b : reg)
      if (b.name == bench_) spec = &b;
    if (!spec)
      throw InvalidConfig("NAME: unknown benchmark '" + bench_ + "' (travex bench --list)");
    BenchContext ctx{TRAVEX_SHARED_DATA, quick_};
    const auto rows = spec->run(ctx);
    nlohmann::json j{
        {"bench", bench_}, {"machine", machineDescription()}, {"results", nlohmann::json::array()}};
    for (const auto& r : rows) {
      nlohmann::json row{{"case", r.case_name}, {"value", r.value}, {"unit", r.unit}};
      if (!r.baseline_case.empty()) {
        row["baseline_case"] = r.baseline_case;
        row["baseline_value"] = r.baseline_value;
        row["ratio"] = r.baseline_value != 0.0 ? r.value / r.baseline_value : 0.0;
      }
      if (!r.note.empty()) row["note"] = r.note;
      j["results"].push_back(row);
    }
    if (out_opt_->count() > 0) writeSummary(opts_.outDir(), j, params);
    if (json_) {
      std::cout << j.dump(2) << "\n";
      return 0;
    }
    std::cout << "bench " << bench_ << " on " << machineDescription() << "\n";
    for (const auto& r : rows) {
      std::cout << std::left << std::setw(44) << r.case_name << std::right << std::setw(12)
                << std::setprecision(4) << r.value << " " << std::left << std::setw(10) << r.unit;
      if (!r.baseline_case.empty())
        std::cout << " vs " << r.baseline_case << " " << r.baseline_value << " " << r.unit
                  << " (ratio " << (r.baseline_value != 0 ? r.value / r.baseline_value : 0.0)
                  << ")";
      if (!r.note.empty()) std::cout << "  " << r.note;
      std::cout << "\n";
    }
    return 0;
  }

 private:
  std::string bench_;
  bool list_ = false, json_ = false, quick_ = false;
  CommonOptions opts_;
  CLI::Option* out_opt_ = nullptr;
};

}  // namespace
}  // namespace travex::tools

using travex::tools::BenchCommand;
TRAVEX_REGISTER_COMMAND(BenchCommand)
