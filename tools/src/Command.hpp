#pragma once
// Subcommand registry of the travex executable. Each subcommand lives in its own file and
// registers itself with a static TRAVEX_REGISTER_COMMAND(ClassName) so that adding a command
// touches no shared file. A command adds its options in configure() and does its work in run().

#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace travex::tools {

class Command {
 public:
  virtual ~Command() = default;
  [[nodiscard]] virtual std::string name() const = 0;
  [[nodiscard]] virtual std::string description() const = 0;
  /// Adds the subcommand's options to `app` (the subcommand's own CLI::App).
  virtual void configure(CLI::App& app) = 0;
  /// Does the work. @return the exit code (0 on success). Throws travex::InvalidInput /
  /// InvalidConfig for bad input (exit 2); any other exception is an internal failure (exit 1).
  virtual int run() = 0;
};

using CommandFactory = std::function<std::unique_ptr<Command>()>;

inline std::vector<CommandFactory>& commandRegistry() {
  static std::vector<CommandFactory> registry;
  return registry;
}

inline bool registerCommand(CommandFactory f) {
  commandRegistry().push_back(std::move(f));
  return true;
}

}  // namespace travex::tools

#define TRAVEX_REGISTER_COMMAND(Class)                                               \
  namespace {                                                                        \
  [[maybe_unused]] const bool kRegistered##Class = ::travex::tools::registerCommand( \
      [] { return std::unique_ptr<::travex::tools::Command>(new Class()); });        \
  }
