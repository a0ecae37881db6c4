#pragma once
// Shared test helpers: a temporary folder removed at the end of the test, whole-file read/write,
// and running the built `travex` executable (TRAVEX_EXE) with its exit code, stdout and stderr
// captured. Used by the CLI tests in tests/tools/ and, through tests/perception/TestFiles.hpp, by
// the reader tests.
//
// runTravex starts the executable with fork + execv (no shell, so arguments need no quoting),
// in an optional working folder, with stdin from /dev/null and stdout/stderr captured in files of
// a private folder that is removed before it returns (so nothing of the capture lands in folders
// a test inspects).

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

namespace travex::test {

namespace fs = std::filesystem;

/// A fresh, uniquely named folder under the system temp dir, removed with its content on
/// destruction. The name carries the running test's name (when inside a test) and the pid, so
/// leftovers of a crashed run can be traced to their test.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix = "travex") {
    std::string test = "none";
    if (const auto* info = ::testing::UnitTest::GetInstance()->current_test_info())
      test = info->name();
    static std::atomic<unsigned> counter{0};
    std::random_device rd;
    path_ = fs::temp_directory_path() /
            (prefix + "-" + test + "-" + std::to_string(::getpid()) + "-" +
             std::to_string(counter++) + "-" + std::to_string(rd() & 0xFFFFFu));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  [[nodiscard]] const fs::path& path() const { return path_; }
  /// The path of `name` inside the folder, as a string (the readers take std::string paths).
  [[nodiscard]] std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

/// The whole content of a file, bytes as they are ("" when it cannot be opened).
inline std::string slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Writes `bytes` to `path`, replacing it.
inline void writeFile(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

/// Number of lines of a text ("a\n" and "a" are one line, "" none).
inline std::size_t lineCount(const std::string& s) {
  std::size_t n = 0;
  for (char c : s) n += c == '\n';
  return n + (!s.empty() && s.back() != '\n');
}

/// What a run of the executable gave.
struct RunResult {
  int code = -1;    ///< exit code; -1 when killed by a signal or when it could not start
  int signal = 0;   ///< the signal that ended it, 0 if it exited
  std::string out;  ///< everything written to stdout
  std::string err;  ///< everything written to stderr
};

/// Runs `TRAVEX_EXE args...` and waits for it.
/// @param args the arguments after the executable's name, one per element (not shell-quoted)
/// @param cwd working folder of the child; empty = the test's working folder
inline RunResult runTravex(const std::vector<std::string>& args, const fs::path& cwd = {}) {
  const TempDir capture("travex-run");
  const std::string out_path = capture.file("stdout.txt"), err_path = capture.file("stderr.txt");
  const std::string exe = TRAVEX_EXE, dir = cwd.string();
  // Everything the child needs is built before fork: after it only async-signal-safe calls.
  std::vector<std::string> argv_s;
  argv_s.push_back(exe);
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);

  RunResult r;
  const pid_t pid = ::fork();
  if (pid < 0) {
    r.err = "runTravex: fork failed";
    return r;
  }
  if (pid == 0) {
    const int in = ::open("/dev/null", O_RDONLY);
    const int out = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (in < 0 || out < 0 || err < 0 || ::dup2(in, 0) < 0 || ::dup2(out, 1) < 0 ||
        ::dup2(err, 2) < 0)
      ::_exit(126);
    if (!dir.empty() && ::chdir(dir.c_str()) != 0) ::_exit(126);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      r.err = "runTravex: waitpid failed";
      return r;
    }
  }
  if (WIFEXITED(status)) r.code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  r.out = slurp(out_path);
  r.err = slurp(err_path);
  return r;
}

}  // namespace travex::test
