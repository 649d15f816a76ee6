#pragma once
// Progress of long runs on stderr: a refreshing line on a terminal (simulated time,
// steps/s, ETA), one line per minute otherwise (logs, make -j).
#include <chrono>
#include <string>

namespace ws::dem::io {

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
