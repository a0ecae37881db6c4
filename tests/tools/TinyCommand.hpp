#pragma once
// Helpers of the explore and tour CLI tests: the tiny world, running `travex ARGS` through the
// shell with stdout and stderr kept in a folder the test inspects, and reading a JSON file.

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kTiny = fs::path(TRAVEX_SOURCE_DIR) / "datasets" / "worlds" / "tiny";

/// Runs `travex ARGS`, stdout and stderr to files in `dir`; returns the exit code.
inline int travex(const std::string& args, const fs::path& dir, std::string* err = nullptr) {
  fs::create_directories(dir);
  const std::string cmd = "'" + std::string(TRAVEX_EXE) + "' " + args + " > '" +
                          (dir / "stdout.txt").string() + "' 2> '" + (dir / "stderr.txt").string() +
                          "'";
  const int status = std::system(cmd.c_str());
  if (err) {
    std::ifstream in(dir / "stderr.txt");
    std::stringstream ss;
    ss << in.rdbuf();
    *err = ss.str();
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

inline json readJson(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

}  // namespace
