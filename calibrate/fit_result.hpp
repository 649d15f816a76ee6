// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The result of a least-squares fit and its robust-loss option: what the fits
// (calibrate/least_squares.hpp) return and the Ceres plumbing (calibrate/ceres_report.hpp)
// fills, with the standard-error convention least_squares.hpp describes.
#include <cstddef>
#include <string>
#include <vector>

namespace ws::calib {

/// Optional robust loss (a one-line switch).
struct LossSpec {
  enum class Kind { None, Huber, Cauchy };
  Kind kind = Kind::None;
  double scale = 1.0;  ///< residual scale where the loss turns robust (units of y / sigma)
  /// "none", "huber", "huber:0.5", "cauchy", "cauchy:2" (InputError otherwise).
  static LossSpec parse(const std::string& text);
  std::string to_string() const;
};

struct Estimate {
  std::string name;
  double value = 0.0;
  double se = 0.0;  ///< NaN when unavailable (no degrees of freedom)
};

struct FitResult {
  std::vector<Estimate> params;
  std::vector<double> covariance;  ///< p x p row-major, after scaling
  std::size_t n_points = 0;
  std::size_t dof = 0;
  double rss = 0.0;  ///< sum of squared (weighted) residuals, without the robust loss
  double rms = 0.0;  ///< sqrt(rss / n)
  std::string loss = "none";
  std::string rss_note;  ///< how rss was formed when not plain (e.g. GLS)
  const Estimate& operator[](const std::string& name) const;
};

}  // namespace ws::calib
