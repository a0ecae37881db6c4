// travex params: lists every parameter with its effective value, unit and meaning.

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
    app.add_flag("--json", json_, "print one JSON object instead of a table");
  }
  int run() override {
    const Parameters p = opts_.resolve();
    if (json_) {
      std::cout << p.toJson().dump(2) << "\n";
      return 0;
    }
    const auto values = p.toJson();
    std::cout << "# profile: " << profileName(p.profile()) << "\n";
    std::cout << std::left << std::setw(24) << "name" << std::setw(14) << "value" << std::setw(8)
              << "unit" << std::setw(16) << "symbol"
              << "meaning\n";
    for (const auto& s : parameterTable()) {
      std::cout << std::left << std::setw(24) << s.name << std::setw(14) << values[s.name].dump()
                << std::setw(8) << s.unit << std::setw(16) << s.symbol << s.meaning;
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
  bool json_ = false;
};

}  // namespace
}  // namespace travex::tools

using travex::tools::ParamsCommand;
TRAVEX_REGISTER_COMMAND(ParamsCommand)
