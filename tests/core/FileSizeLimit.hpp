#pragma once
// Runs test code under a file-size limit (RLIMIT_FSIZE) in a forked child: with SIGXFSZ ignored,
// a write beyond the limit fails with EFBIG, as a write to a full disk fails with ENOSPC, which
// is what the writers must report instead of leaving a truncated file.

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <exception>
#include <functional>
#include <iostream>

namespace travex::test {

/// Runs `body` in a child process whose files may grow to `bytes`. @return true when `body`
/// returned true there (it prints why not on stderr); an exception counts as false.
inline bool underFileSizeLimit(rlim_t bytes, const std::function<bool()>& body) {
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{bytes, bytes};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    bool ok = false;
    try {
      ok = body();
    } catch (const std::exception& e) {
      std::cerr << "unexpected exception: " << e.what() << "\n";
    }
    std::cerr.flush();
    ::_exit(ok ? 0 : 1);
  }
  int status = 0;
  if (pid < 0 || ::waitpid(pid, &status, 0) != pid) return false;
  return WIFEXITED(status) && WEXITSTATUS(status) == 0;
}

}  // namespace travex::test
