// Minimal fork-join over an index range.
#pragma once

#include <algorithm>
#include <functional>
#include <thread>
#include <vector>

namespace fringe {

// The threads a request for `threads` gets: itself when positive, else
// every core (std::thread::hardware_concurrency(), at least 1).
inline int ThreadsFor(int threads) {
  return threads > 0 ? threads
                     : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// Calls fn(begin, end) on `threads` contiguous chunks of [0, count), one per
// thread (the calling thread takes the first), and waits for all.
// threads <= 0 means std::thread::hardware_concurrency().
inline void ParallelFor(int count, int threads, const std::function<void(int, int)>& fn) {
  threads = std::clamp(ThreadsFor(threads), 1, std::max(1, count));
  if (threads == 1) {
    fn(0, count);
    return;
  }
  std::vector<std::jthread> workers;
  const int chunk = (count + threads - 1) / threads;
  for (int t = 1; t < threads; ++t) {
    const int b = t * chunk, e = std::min(count, b + chunk);
    if (b < e) workers.emplace_back([&fn, b, e] { fn(b, e); });
  }
  fn(0, std::min(count, chunk));
}

}  // namespace fringe
