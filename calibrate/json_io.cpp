// SPDX-License-Identifier: GPL-3.0-or-later
#include "calibrate/json_io.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <fstream>

#include "common/error.hpp"

namespace ws::calib {

nlohmann::json number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json covariance_json(const std::vector<std::string>& names, const std::vector<double>& C) {
  std::size_t p = 0;
  while (p * p < C.size()) ++p;
  if (p == 0 || p * p != C.size() || p > names.size()) return nullptr;
  nlohmann::json m = nlohmann::json::array(), r = nlohmann::json::array();
  for (std::size_t i = 0; i < p; ++i) {
    nlohmann::json mi = nlohmann::json::array(), ri = nlohmann::json::array();
    for (std::size_t j = 0; j < p; ++j) {
      mi.push_back(number(C[i * p + j]));
      ri.push_back(number(C[i * p + j] / std::sqrt(C[i * p + i] * C[j * p + j])));
    }
    m.push_back(mi);
    r.push_back(ri);
  }
  return {{"parameters", std::vector<std::string>(names.begin(), names.begin() + static_cast<long>(p))},
          {"matrix", m},
          {"correlation", r}};
}

}  // namespace ws::calib
