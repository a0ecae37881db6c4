// travex params: lists every parameter with its effective value, unit and meaning.

#include <algorithm>
#include <iomanip>
#include <iostream>

#include "Command.hpp"
#include "Common.hpp"

namespace travex::tools {
namespace {

class ParamsCommand : public Command {
 public:
  std::string name() const override { return "params"; }
  std::string description() const override {
    return "List all parameters (paper Table 3 and module parameters) with value, unit and meaning";
  }
  void configure(CLI::App& app) override {
    opts_.add(app, ".", false);
    out_opt_ = app.get_option("--out");
    app.add_flag("--json", json_, "print one JSON object instead of a table");
  }
  int run() override {
    const Parameters p = opts_.resolve();
    // Like gtsp, params prints; with an explicit --out it also records the effective parameters.
    if (out_opt_->count() > 0)
      writeSummary(opts_.outDir(), nlohmann::json{{"profile", profileName(p.profile())}}, p);
    if (json_) {
      std::cout << p.toJson().dump(2) << "\n";
      return 0;
    }
    const auto values = p.toJson();
    // Each column is as wide as its longest entry plus two spaces, so a long name or value
    // never runs into the next column (a fixed width once printed
    // "spatial_goal_min_new_cells10").
    std::size_t wName = 4, wValue = 5, wUnit = 4, wSymbol = 6;
    for (const auto& s : parameterTable()) {
      wName = std::max(wName, s.name.size());
      wValue = std::max(wValue, values[s.name].dump().size());
      wUnit = std::max(wUnit, s.unit.size());
      wSymbol = std::max(wSymbol, s.symbol.size());
    }
    const auto col = [](std::size_t w) { return std::setw(static_cast<int>(w + 2)); };
    std::cout << "# profile: " << profileName(p.profile()) << "\n";
    std::cout << std::left << col(wName) << "name" << col(wValue) << "value" << col(wUnit) << "unit"
              << col(wSymbol) << "symbol"
              << "meaning\n";
    for (const auto& s : parameterTable()) {
      std::cout << std::left << col(wName) << s.name << col(wValue) << values[s.name].dump()
                << col(wUnit) << s.unit << col(wSymbol) << s.symbol << s.meaning;
      if (!s.choices.empty()) {
        std::cout << " (";
        for (std::size_t i = 0; i < s.choices.size(); ++i)
          std::cout << (i ? "|" : "") << s.choices[i];
        std::cout << ")";
      }
      std::cout << "\n";
    }
    return 0;
  }

 private:
  CommonOptions opts_;
  CLI::Option* out_opt_ = nullptr;
  bool json_ = false;
};

}  // namespace
}  // namespace travex::tools

using travex::tools::ParamsCommand;
TRAVEX_REGISTER_COMMAND(ParamsCommand)
