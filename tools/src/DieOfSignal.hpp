#pragma once
// Ending the process by a signal, as its default action would: the exit status then tells
// whoever started travex which signal stopped it (the shell's 128 + N).

#include <pthread.h>
#include <unistd.h>

#include <csignal>

namespace travex::tools {

/// Restores `sig`'s default action, unblocks it and raises it; if the process survives that
/// (the init process of a PID namespace discards default-action signals), exits 128 + sig.
/// Async-signal-safe: usable from a handler.
[[noreturn]] inline void dieOfSignal(int sig) noexcept {
  std::signal(sig, SIG_DFL);
  sigset_t one;
  sigemptyset(&one);
  sigaddset(&one, sig);
  pthread_sigmask(SIG_UNBLOCK, &one, nullptr);
  std::raise(sig);
  _exit(128 + sig);
}

}  // namespace travex::tools
