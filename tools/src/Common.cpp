#include "Common.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <set>
#include <sstream>

#include "travex/core/AtomicFile.hpp"
#include "travex/core/Error.hpp"

namespace travex::tools {

void CommonOptions::add(CLI::App& app, const std::string& default_out, bool with_seed) {
  app.add_option("--config", config, "YAML file of parameter overrides");
  app.add_option("--set", sets,
                 "parameter override name=value (repeatable; travex params lists names)")
      ->take_all();
  app.add_option("--profile", profile, "parameter profile: small|large|real (Table 3 column)");
  if (with_seed)
    app.add_option("--seed", seed, "random seed; the same seed reproduces the run")
        ->check(unsignedInteger());
  auto* o = app.add_option("--out", out, "output folder (created if missing)");
  if (default_out.empty()) {
    o->required();
  } else {
    out = default_out;
    if (default_out != ".")  // "." : commands that write only with an explicit --out
      o->description("output folder (created if missing; default " + default_out + ")");
  }
  app.add_flag("--progress", progress, "show progress on stderr even when it is not a terminal");
}

Parameters CommonOptions::resolve(const std::optional<std::string>& world_profile,
                                  const std::vector<std::pair<std::string, double>>& implied,
                                  const YAML::Node& world_parameters,
                                  const std::string& world_source) const {
  Profile p = Profile::Small;
  if (!profile.empty())
    p = parseProfile(profile, "--profile");
  else if (world_profile)
    p = parseProfile(*world_profile, world_source + ": profile");
  Parameters params(p);
  for (const auto& [name, value] : implied) params.set(name, value, world_source);
  params.applyYaml(world_parameters, world_source + " parameters");
  if (!config.empty()) params.applyYamlFile(config);
  for (const auto& s : sets) params.applyAssignment(s, "--set");
  return params;
}

CLI::Validator unsignedInteger(std::uint64_t min, std::uint64_t max) {
  return CLI::Validator(
      [min, max](std::string& text) -> std::string {
        const std::string want = "must be an integer from " + std::to_string(min) + " to " +
                                 std::to_string(max) + ", got '" + text + "'";
        if (text.empty() || text.size() > 20 ||
            text.find_first_not_of("0123456789") != std::string::npos)
          return want;
        errno = 0;
        const unsigned long long v = std::strtoull(text.c_str(), nullptr, 10);
        if (errno == ERANGE || v < min || v > max) return want;
        return {};
      },
      "UINT");
}

CLI::Validator decimalNumber() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        if (text.find_first_of("xX") != std::string::npos)
          return "must be a decimal number, got '" + text + "'";
        return {};
      },
      "");
}

bool CommonOptions::showProgress() const { return progress || ::isatty(STDERR_FILENO) == 1; }

std::filesystem::path CommonOptions::outDir() const {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw InvalidInput("--out " + out + ": cannot create folder: " + ec.message());
  // One command at a time per folder: two runs into one --out each exited 0 over a mix of both
  // runs' files. An advisory lock on the folder itself (no lock file is left), held until the
  // process ends; a file system without flock is not refused.
  {
    static std::set<std::string> locked;  // a second outDir() of the same folder keeps its lock
    const std::string key = fs::weakly_canonical(fs::path(out), ec).string();
    if (locked.count(key) == 0) {
      const int fd = ::open(out.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
      if (fd >= 0 && ::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        const int e = errno;
        ::close(fd);
        if (e == EWOULDBLOCK)
          throw InvalidInput("--out " + out + ": another travex command is writing into it");
      } else if (fd >= 0) {
        locked.insert(key);  // the descriptor stays open: the lock ends with the process
      }
    }
  }
  // Writable now, not only after hours of work: a probe file is created and removed (mkstemp:
  // a probe a killed process left behind cannot collide with this one's).
  {
    std::string probe = (fs::path(out) / ".travex-write-probe-XXXXXX").string();
    const int fd = ::mkstemp(probe.data());
    if (fd < 0)
      throw InvalidInput("--out " + out + ": cannot write there: " + std::strerror(errno));
    ::close(fd);
    ::unlink(probe.c_str());
  }
  // summary.json, written last, says the folder's outputs are complete; a previous run's no
  // longer does once this run starts replacing them (an interrupted re-run would leave it
  // beside a mix of both runs' files).
  fs::remove(fs::path(out) / "summary.json", ec);
  return fs::path(out);
}

void writeJsonFile(const std::filesystem::path& file, const nlohmann::json& j) {
  writeTextAtomically(file, j.dump(2) + "\n");
}

void writeSummary(const std::filesystem::path& dir, nlohmann::json j, const Parameters& params) {
  j["parameters"] = params.toJson();
  writeJsonFile(dir / "summary.json", j);
}

std::vector<double> parseNumberList(const std::string& text, std::size_t n,
                                    const std::string& flag) {
  std::vector<double> v;
  // getline drops one trailing empty item: "1,2," would read as "1,2".
  if (!text.empty() && text.back() == ',')
    throw InvalidConfig(flag + ": '" + text + "' ends with a comma");
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      std::size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (...) {
      throw InvalidConfig(flag + ": '" + item + "' is not a number");
    }
    // "nan" and "inf" parse, and used to reach the crops as a pose that dropped every point.
    if (!std::isfinite(v.back())) throw InvalidConfig(flag + ": '" + item + "' is not finite");
  }
  if (v.size() != n)
    throw InvalidConfig(flag + ": expected " + std::to_string(n) +
                        " comma-separated numbers, got " + std::to_string(v.size()));
  return v;
}

}  // namespace travex::tools
