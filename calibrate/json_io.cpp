// SPDX-License-Identifier: GPL-3.0-or-later
#include "calibrate/json_io.hpp"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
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

nlohmann::json estimate_json(double value, double se) { return {{"value", number(value)}, {"stderr", number(se)}}; }

nlohmann::json residual_json(const FitResult& f) {
  const double chi2_red = f.dof > 0 ? f.rss / static_cast<double>(f.dof) : NAN;
  return {{"rss", f.rss},
          {"rms", f.rms},
          {"dof", f.dof},
          {"chi2_red", number(chi2_red)},
          {"birge", number(std::isfinite(chi2_red) ? std::sqrt(std::max(1.0, chi2_red)) : NAN)}};
}

nlohmann::json yield_covariance_json(const FitResult& f) {
  const auto& C = f.covariance;  // 2 x 2, row-major, parameters (mu, c)
  if (C.size() != 4) return nullptr;
  nlohmann::json j = covariance_json({"mu", "c_star"}, C);
  j["mu_mu"] = number(C[0]);
  j["mu_c_star"] = number(C[1]);
  j["c_star_c_star"] = number(C[3]);
  j["correlation_mu_c_star"] = number(C[1] / std::sqrt(C[0] * C[3]));
  return j;
}

}  // namespace ws::calib
