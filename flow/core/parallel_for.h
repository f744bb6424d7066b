// parallel_for.h — the one thread pool: body(i) for every i in [0, n) on up to `threads` threads.
//
// Work is handed out one index at a time (items may differ widely in cost; sort them by cost to
// balance). The calling thread works too. If bodies throw, the remaining indices are skipped and
// the exception of the lowest failed index is rethrown here, so a failure is reported the same way
// on any number of threads.
#pragma once
#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace flow {

template <class Body>
void parallel_for(int n, int threads, const Body& body) {
  std::atomic<int> next{0};
  std::exception_ptr failure;
  int failed_at = n;
  std::mutex failure_mutex;
  const auto worker = [&] {
    for (int i; (i = next++) < n;) {
      try {
        body(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(failure_mutex);
        if (i < failed_at) failed_at = i, failure = std::current_exception();
        next = n;  // stop handing out work
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min(threads, n); ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace flow
