// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Progress of long runs on stderr: a refreshing line on a terminal (simulated time,
// steps/s, ETA), one line per minute otherwise (logs, make -j).
#include <chrono>
#include <ctime>
#include <string>

namespace ws::dem::io {

/// CPU time of the process, all threads together [s] (the cost a user pays on a shared machine).
inline double process_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

class Progress {
 public:
  explicit Progress(std::string label, bool enabled = true, std::string rate_unit = "steps/s");
  /// Report `done` of `total` units (steps), with the simulated time.
  void update(double done, double total, double sim_time);
  void finish(const std::string& summary);

 private:
  std::string label_, unit_;
  bool enabled_, tty_;
  std::chrono::steady_clock::time_point start_, last_;
  double last_done_ = 0;
};

}  // namespace ws::dem::io
