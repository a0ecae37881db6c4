#pragma once
// Benchmark registry for `travex bench NAME`. Each benchmark (src/bench/<Name>Bench.cpp) measures
// a component against a baseline in the same run and returns rows; timing goes through Google
// Benchmark (measureSeconds), never through ad-hoc clocks in tests.

#include <functional>
#include <string>
#include <vector>

namespace travex::tools {

/// One row of a benchmark's output (cli.md's `travex bench --json` schema).
struct BenchResult {
  std::string case_name;  ///< e.g. "update+predict n=2000"
  double value = 0.0;
  std::string unit;           ///< e.g. "ms", "frames/s"
  std::string baseline_case;  ///< empty when the row has no baseline
  double baseline_value = 0.0;
  std::string note;  ///< free text (target, instance size…)
};

struct BenchContext {
  std::string shared_data;  ///< ../shared/data; the built-in worlds come from findDataset()
  bool quick = false;       ///< --quick: fewer repetitions / instances
};

using BenchFunction = std::function<std::vector<BenchResult>(const BenchContext&)>;

struct BenchSpec {
  std::string name, description;
  BenchFunction run;
};

inline std::vector<BenchSpec>& benchRegistry() {
  static std::vector<BenchSpec> registry;
  return registry;
}
inline bool registerBench(std::string name, std::string description, BenchFunction f) {
  benchRegistry().push_back({std::move(name), std::move(description), std::move(f)});
  return true;
}

/// Mean wall seconds per call of `fn`, measured by Google Benchmark for at least `min_time_s`.
double measureSeconds(const std::string& name, const std::function<void()>& fn,
                      double min_time_s = 0.5);

}  // namespace travex::tools

#define TRAVEX_REGISTER_BENCH(id, name, description, fn)                                          \
  namespace {                                                                                     \
  [[maybe_unused]] const bool kBench##id = ::travex::tools::registerBench(name, description, fn); \
  }
