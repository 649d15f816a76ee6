// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Test helper: mean and sample standard deviation.
#include <cmath>
#include <vector>

namespace ws::calib::test {

struct Stats {
  double mean = 0, sd = 0;
};
inline Stats stats(const std::vector<double>& v) {
  Stats s;
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = std::sqrt(s.sd / static_cast<double>(v.size() - 1));
  return s;
}

}  // namespace ws::calib::test

#include <sstream>
#include <string>

namespace ws::calib::test {

/// The lines of a text (CSV output).
inline std::vector<std::string> lines(const std::string& text) {
  std::istringstream in(text);
  std::vector<std::string> out;
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

}  // namespace ws::calib::test
