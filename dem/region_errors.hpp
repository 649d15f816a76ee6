// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// An exception may not leave an OpenMP parallel region: the program would terminate with a
// bare "terminate called" (an allocation that fails while the neighbour list grows, issue 32
// item 8). The work a thread does inside a region that can throw runs through
// RegionErrors::run(), which keeps the first exception of all threads; after the region,
// rethrow() throws it on the thread that started the region, where main() turns it into its
// message and exit code (docs/reliability.md).
#include <atomic>
#include <exception>
#include <mutex>

namespace ws::dem {

class RegionErrors {
 public:
  /// f(), keeping the exception it throws; nothing once any thread has failed.
  template <class F>
  void run(F&& f) noexcept {
    if (failed()) return;
    try {
      f();
    } catch (...) {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (!first_) first_ = std::current_exception();
      failed_.store(true, std::memory_order_release);
    }
  }
  /// Whether any thread's work threw (a thread then skips what depends on the others' work).
  bool failed() const noexcept { return failed_.load(std::memory_order_acquire); }
  /// After the region: the first exception kept, if any.
  void rethrow() const {
    if (first_) std::rethrow_exception(first_);
  }

 private:
  std::mutex mutex_;
  std::exception_ptr first_;
  std::atomic<bool> failed_{false};
};

}  // namespace ws::dem
