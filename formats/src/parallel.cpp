#include "navforge/formats/parallel.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace navforge {

void parallel_for(size_t n, int threads, const std::function<void(size_t)>& fn) {
  if (threads <= 1 || n <= 1) {
    for (size_t i = 0; i < n; ++i) fn(i);
    return;
  }
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto worker = [&] {
    for (size_t i; !failed && (i = next++) < n;) {
      try {
        fn(i);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        failed = true;
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads && size_t(t) < n; ++t) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

void ordered_pipeline(size_t n, int threads, const std::function<void(size_t, std::string&)>& produce,
                      const std::function<void(size_t, const std::string&)>& consume) {
  if (threads <= 1 || n <= 1) {
    std::string buffer;
    for (size_t i = 0; i < n; ++i) {
      buffer.clear();
      produce(i, buffer);
      consume(i, buffer);
    }
    return;
  }
  // Item i is produced into slot i % ring once item i − ring has been consumed from it.
  const size_t ring = 2 * size_t(threads);
  std::vector<std::string> slots(ring);
  std::vector<size_t> held(ring, ~size_t(0));  // the last item produced into each slot
  std::mutex m;
  std::condition_variable changed;
  size_t next = 0, consumed = 0;
  bool stop = false;
  std::exception_ptr error;
  auto fail = [&](std::exception_ptr e) {
    {
      std::lock_guard<std::mutex> lock(m);
      if (!error) error = e;
      stop = true;
    }
    changed.notify_all();
  };
  auto worker = [&] {
    for (;;) {
      size_t i;
      {
        std::unique_lock<std::mutex> lock(m);
        if (stop || next >= n) return;
        i = next++;
        changed.wait(lock, [&] { return stop || consumed + ring > i; });
        if (stop) return;
      }
      try {
        slots[i % ring].clear();
        produce(i, slots[i % ring]);
      } catch (...) {
        fail(std::current_exception());
        return;
      }
      {
        std::lock_guard<std::mutex> lock(m);
        held[i % ring] = i;
      }
      changed.notify_all();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 0; t < threads && size_t(t) < n; ++t) pool.emplace_back(worker);
  for (size_t i = 0; i < n; ++i) {
    {
      std::unique_lock<std::mutex> lock(m);
      changed.wait(lock, [&] { return stop || held[i % ring] == i; });
      if (stop) break;
    }
    try {
      consume(i, slots[i % ring]);
    } catch (...) {
      fail(std::current_exception());
      break;
    }
    {
      std::lock_guard<std::mutex> lock(m);
      ++consumed;
    }
    changed.notify_all();
  }
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

double now_seconds() {
  using namespace std::chrono;
  return duration<double>(steady_clock::now().time_since_epoch()).count();
}

}  // namespace navforge
