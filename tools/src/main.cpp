// travex: autonomous exploration with simultaneous environment and traversability model learning.
// Dispatches to the registered subcommands; maps exceptions to the exit codes of cli.md
// (2 = bad usage or input, 1 = internal failure).

#include <algorithm>
#include <cstdio>
#include <exception>
#include <iostream>

#include "Command.hpp"
#include "travex/core/Error.hpp"

int main(int argc, char** argv) {
  using travex::tools::Command;
  CLI::App app{
      "travex: a legged robot explores unknown terrain and learns, while it explores, a map of "
      "the\n"
      "place and how costly each terrain is to walk on with each of its gaits\n"
      "(Pragr, Bayer & Faigl 2022)."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "travex 0.1.0");

  std::vector<std::unique_ptr<Command>> commands;
  for (const auto& make : travex::tools::commandRegistry()) commands.push_back(make());
  std::sort(commands.begin(), commands.end(),
            [](const auto& a, const auto& b) { return a->name() < b->name(); });
  std::vector<std::pair<CLI::App*, Command*>> subs;
  for (auto& c : commands) {
    CLI::App* sub = app.add_subcommand(c->name(), c->description());
    c->configure(*sub);
    subs.emplace_back(sub, c.get());
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::Success& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One clear line; CLI11 would print the whole help. A misspelt subcommand would read "A
    // subcommand is required", so name it.
    if (argc > 1 && argv[1][0] != '-' && std::none_of(subs.begin(), subs.end(), [&](const auto& s) {
          return s.second->name() == argv[1];
        })) {
      std::cerr << "travex: unknown subcommand '" << argv[1] << "' (travex --help lists them)\n";
      return 2;
    }
    std::cerr << "travex: " << e.what() << " (see travex --help)\n";
    return 2;
  }

  for (auto& [sub, cmd] : subs) {
    if (!sub->parsed()) continue;
    try {
      return cmd->run();
    } catch (const travex::InvalidInput& e) {
      std::cerr << "travex " << cmd->name() << ": " << e.what() << "\n";
      return 2;
    } catch (const travex::InvalidConfig& e) {
      std::cerr << "travex " << cmd->name() << ": " << e.what() << "\n";
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "travex " << cmd->name() << ": internal error: " << e.what() << "\n";
      return 1;
    }
  }
  return 2;
}
