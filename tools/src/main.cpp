// travex: autonomous exploration with simultaneous environment and traversability model learning.
// Dispatches to the registered subcommands; maps exceptions to the exit codes of cli.md
// (2 = bad usage or input, 1 = internal failure).

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <exception>
#include <iostream>

#include "Command.hpp"
#include "DieOfSignal.hpp"
#include "travex/core/AtomicFile.hpp"
#include "travex/core/Error.hpp"

namespace {

/// SIGINT, SIGTERM, SIGHUP: remove the temporary files of writes in progress (their final names
/// are only ever complete files), then die by the signal as without the handler.
/// The process always ends here: a temporary it was writing is gone, so it cannot go on (as the
/// init process of a container, the default action would be discarded and the run continue).
extern "C" void removeTemporariesAndDie(int sig) {
  travex::removeTemporaryFilesForSignal();
  travex::tools::dieOfSignal(sig);
}

void installSignalHandlers() {
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
    // A signal ignored at start stays ignored: nohup (SIGHUP) and a shell's background jobs
    // (SIGINT) rely on it, and travex experiment passes the disposition on to its runs.
    struct sigaction old {};
    if (sigaction(sig, nullptr, &old) == 0 && old.sa_handler == SIG_IGN) continue;
    struct sigaction sa {};
    sa.sa_handler = removeTemporariesAndDie;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESETHAND;
    sigaction(sig, &sa, nullptr);
  }
  // A file-size limit (ulimit -f) then fails the write (EFBIG), which is reported and cleaned
  // up like a full disk, instead of killing the process with a half-written temporary file.
  std::signal(SIGXFSZ, SIG_IGN);
}

/// Everything a command printed reached stdout (gtsp and params print their only result there).
bool stdoutWritten() {
  std::cout.flush();
  return static_cast<bool>(std::cout) && std::fflush(stdout) == 0;
}

}  // namespace

int main(int argc, char** argv) {
  using travex::tools::Command;
  installSignalHandlers();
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
    // A flag of a subcommand names the subcommand, as its run's errors do.
    const std::string sub_name =
        argc > 1 && std::any_of(subs.begin(), subs.end(),
                                [&](const auto& s) { return s.second->name() == argv[1]; })
            ? std::string(argv[1])
            : std::string();
    const std::string prog = sub_name.empty() ? "travex" : "travex " + sub_name;
    std::cerr << prog << ": " << e.what() << " (see " << prog << " --help)\n";
    return 2;
  }

  for (auto& [sub, cmd] : subs) {
    if (!sub->parsed()) continue;
    try {
      const int code = cmd->run();
      if (!stdoutWritten()) {
        std::cerr << "travex " << cmd->name() << ": cannot write to standard output\n";
        return 2;
      }
      return code;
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
