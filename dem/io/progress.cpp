// SPDX-License-Identifier: GPL-3.0-or-later
#include "dem/io/progress.hpp"

#include <unistd.h>

#include <fmt/format.h>

#include <cstdio>

namespace ws::dem::io {

Progress::Progress(std::string label, bool enabled, std::string rate_unit)
    : label_(std::move(label)), unit_(std::move(rate_unit)), enabled_(enabled), tty_(::isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()), last_(start_) {}

void Progress::update(double done, double total, double sim_time) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  if (since < (tty_ ? 0.5 : 60.0)) return;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const double rate = (done - last_done_) / since;
  const double eta = rate > 0 ? (total - done) / rate : 0.0;
  const std::string line = fmt::format("{}: {:5.1f}%  t = {:.4g} s  {:.3g} {}  elapsed {:.0f} s  ETA {:.0f} s",
                                       label_, 100.0 * done / total, sim_time, rate, unit_, elapsed, eta);
  if (tty_) std::fprintf(stderr, "\r%s\x1b[K", line.c_str());
  else std::fprintf(stderr, "%s\n", line.c_str());
  std::fflush(stderr);
  last_ = now;
  last_done_ = done;
}

void Progress::finish(const std::string& summary) {
  if (!enabled_) return;
  if (tty_) std::fprintf(stderr, "\r\x1b[K");
  std::fprintf(stderr, "%s: %s\n", label_.c_str(), summary.c_str());
}

}  // namespace ws::dem::io
