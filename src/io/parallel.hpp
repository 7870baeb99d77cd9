// The thread pool of sweeps and comparisons: tasks 0..count-1 handed out in order to `jobs`
// threads, each writing its own slot, so the result does not depend on the threads.
#pragma once

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <vector>

namespace ntrailer::detail {

/// Calls task(i) for every i in [0, count) on `jobs` threads (0: all cores; never more than
/// count), the calling thread among them when jobs is 1. `stop`, when set, ends it early: the
/// tasks not started then are never called.
template <class Task>
void parallel_for(std::size_t count, int jobs, Task&& task,
                  const std::atomic<bool>* stop = nullptr) {
  if (jobs <= 0) jobs = int(std::max(1u, std::thread::hardware_concurrency()));
  jobs = int(std::max<std::size_t>(1, std::min<std::size_t>(std::size_t(jobs), count)));
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (;;) {
      if (stop && stop->load()) break;
      const std::size_t i = next.fetch_add(1);
      if (i >= count) break;
      task(i);
    }
  };
  if (jobs == 1) {
    work();
    return;
  }
  std::vector<std::thread> workers;
  for (int w = 0; w < jobs; ++w) workers.emplace_back(work);
  for (std::thread& t : workers) t.join();
}

}  // namespace ntrailer::detail
