#include <gtest/gtest.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "travex/core/Parallel.hpp"

namespace {

/// The CPUs this thread may run on (its affinity mask).
cpu_set_t usableCpus() {
  cpu_set_t mask;
  CPU_ZERO(&mask);
  EXPECT_EQ(::sched_getaffinity(0, sizeof(mask), &mask), 0);
  return mask;
}

TEST(Parallel, ResolveThreadsTakesACountOrOnePerUsableCpu) {
  EXPECT_EQ(travex::resolveThreads(1), 1);
  EXPECT_EQ(travex::resolveThreads(5), 5);
  const cpu_set_t mask = usableCpus();
  EXPECT_EQ(travex::resolveThreads(0), std::max(1, CPU_COUNT(&mask)));
  EXPECT_EQ(travex::resolveThreads(-3), travex::resolveThreads(0));
}

TEST(Parallel, ResolveThreadsCountsOnlyTheCpusOfTheAffinityMask) {
  // As under `taskset -c 0` or a container's cpuset: the machine still reports all its hardware
  // threads, but the process may run on one, and 0 must mean one worker, not hardware_concurrency.
  const cpu_set_t mask = usableCpus();
  if (CPU_COUNT(&mask) < 2)
    GTEST_SKIP() << "this process may use " << CPU_COUNT(&mask)
                 << " CPU; restricting it to one would change nothing";
  int first = 0;
  while (!CPU_ISSET(first, &mask)) ++first;
  const pid_t child = ::fork();  // the restriction stays in the child, away from other tests
  ASSERT_GE(child, 0);
  if (child == 0) {
    cpu_set_t one;
    CPU_ZERO(&one);
    CPU_SET(first, &one);
    if (::sched_setaffinity(0, sizeof(one), &one) != 0) ::_exit(255);
    ::_exit(std::min(travex::resolveThreads(0), 254));  // the exit status carries the count
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status)) << "the child died of signal " << WTERMSIG(status);
  ASSERT_NE(WEXITSTATUS(status), 255) << "sched_setaffinity to CPU " << first << " failed";
  EXPECT_EQ(WEXITSTATUS(status), 1) << "resolveThreads(0) with one usable CPU of "
                                    << std::thread::hardware_concurrency() << " hardware threads";
}

TEST(Parallel, EveryItemRunsOnceOnAWorkerBelowTheCount) {
  for (int threads : {1, 2, 4, 0}) {
    const std::size_t n = 1000;
    std::vector<int> runs(n, 0);  // each item writes only its own entry
    std::vector<std::size_t> worker_of(n, 99);
    travex::parallelFor(n, threads, [&](std::size_t i, std::size_t w) {
      ++runs[i];
      worker_of[i] = w;
    });
    const auto workers = static_cast<std::size_t>(travex::resolveThreads(threads));
    for (std::size_t i = 0; i < n; ++i) {
      ASSERT_EQ(runs[i], 1) << "threads " << threads << ", item " << i;
      ASSERT_LT(worker_of[i], workers);
    }
  }
}

TEST(Parallel, OneWorkerRunsTheItemsInOrderOnTheCallingThread) {
  std::vector<std::size_t> order;
  const auto caller = std::this_thread::get_id();
  bool elsewhere = false;
  travex::parallelFor(5, 1, [&](std::size_t i, std::size_t w) {
    order.push_back(i + 10 * w);
    elsewhere |= std::this_thread::get_id() != caller;
  });
  EXPECT_EQ(order, (std::vector<std::size_t>{0, 1, 2, 3, 4}));
  EXPECT_FALSE(elsewhere);
}

TEST(Parallel, NoItemsCallNothingAndFewItemsStartFewWorkers) {
  int calls = 0;
  travex::parallelFor(0, 8, [&](std::size_t, std::size_t) { ++calls; });
  EXPECT_EQ(calls, 0);
  std::atomic<std::size_t> max_worker{0};
  travex::parallelFor(2, 8, [&](std::size_t, std::size_t w) {
    std::size_t m = max_worker.load();
    while (w > m && !max_worker.compare_exchange_weak(m, w)) {
    }
  });
  EXPECT_LT(max_worker.load(), 2u);
}

TEST(Parallel, AWorkersExceptionReachesTheCallerAfterEveryWorkerReturned) {
  for (int threads : {1, 3}) {
    std::atomic<int> running{0}, after_throw{0};
    std::atomic<bool> thrown{false};
    try {
      travex::parallelFor(10000, threads, [&](std::size_t i, std::size_t) {
        ++running;
        if (thrown) ++after_throw;
        if (i == 50) {
          thrown = true;
          --running;
          throw std::runtime_error("item 50");
        }
        --running;
      });
      FAIL() << "no exception, threads " << threads;
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "item 50");
    }
    EXPECT_EQ(running.load(), 0);               // nobody still inside fn
    EXPECT_LT(after_throw.load(), 10000 - 51);  // the hand-out stopped
  }
}

TEST(Parallel, WorkersThatCannotStartLeaveTheirItemsToTheOthers) {
  // Under an address-space limit most of 256 thread stacks cannot be mapped: before, the
  // half-built pool of joinable threads was destroyed and the process ended in std::terminate.
#if defined(__SANITIZE_THREAD__) || defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "a sanitizer's shadow memory does not fit under the address-space limit";
#endif
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const rlimit limit{512ull << 20, 512ull << 20};
    ::setrlimit(RLIMIT_AS, &limit);
    std::vector<int> runs(20000, 0);
    travex::parallelFor(runs.size(), 256, [&](std::size_t i, std::size_t) { ++runs[i]; });
    for (const int r : runs)
      if (r != 1) ::_exit(3);
    ::_exit(0);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status)) << "the child died of signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
