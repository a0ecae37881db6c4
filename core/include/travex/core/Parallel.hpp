#pragma once
// A parallel loop over independent items for the explorer's slow modules (the spatial information
// gain, the GTSP distance matrix): on a robot's multi-core CPU they would otherwise hold up the
// 20 Hz control loop (docs/benchmarks.md, "Explorer step latency").

#if defined(__linux__)
#include <sched.h>
#endif

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstddef>
#include <exception>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

namespace travex {

/// The number of workers for a `threads` setting: itself when ≥ 1; for 0 (or less), one per CPU
/// this process may use. On Linux that is the calling thread's affinity mask (sched_getaffinity:
/// `taskset`, a container's or batch job's cpuset), which can be far fewer than the machine's
/// std::thread::hardware_concurrency(); elsewhere, or when the mask cannot be read, the latter.
/// Never below 1.
[[nodiscard]] inline int resolveThreads(int threads) {
  if (threads >= 1) return threads;
#if defined(__linux__)
  // cpu_set_t holds 1024 CPUs; a kernel configured for more answers EINVAL, so grow the mask.
  for (int cpus = 1024; cpus <= (1 << 16); cpus *= 2) {
    cpu_set_t* mask = CPU_ALLOC(cpus);
    if (mask == nullptr) break;
    const std::size_t size = CPU_ALLOC_SIZE(cpus);
    CPU_ZERO_S(size, mask);
    const int rc = ::sched_getaffinity(0, size, mask);
    const int err = errno;
    const int count = rc == 0 ? CPU_COUNT_S(size, mask) : 0;
    CPU_FREE(mask);
    if (rc == 0) return std::max(1, count);
    if (err != EINVAL) break;
  }
#endif
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

/// Calls fn(item, worker) for every item in [0, n) on min(resolveThreads(threads), n) workers;
/// the calling thread is worker 0 and the others are started for this call. Items are handed out
/// in increasing order from a shared counter, so fn must write only item `item`'s results and
/// worker `worker`'s scratch: then the result does not depend on the number of workers or on
/// their timing. With one worker no thread is started; workers that cannot be started are done
/// without. The first exception fn throws stops the hand-out and is rethrown here after every
/// worker has returned.
template <typename Fn>
void parallelFor(std::size_t n, int threads, Fn&& fn) {
  const std::size_t workers =
      std::min<std::size_t>(static_cast<std::size_t>(resolveThreads(threads)), n);
  if (workers <= 1) {
    for (std::size_t i = 0; i < n; ++i) fn(i, std::size_t{0});
    return;
  }
  std::atomic<std::size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&](std::size_t worker) {
    try {
      for (std::size_t i = next++; i < n && !failed.load(std::memory_order_relaxed); i = next++)
        fn(i, worker);
    } catch (...) {
      const std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
      failed = true;
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(workers - 1);
  // A thread that cannot be started (a process or cgroup thread limit, no memory for its stack)
  // leaves its items to the workers already running: the result is the same.
  try {
    for (std::size_t w = 1; w < workers; ++w) pool.emplace_back(work, w);
  } catch (const std::system_error&) {
  }
  work(0);
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace travex
