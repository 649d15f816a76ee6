// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Least-squares fits with Ceres and their uncertainties (docs/physics.md §7: every fit
// reports its parameters with standard errors, the number of points and its
// residual; a fit on too few or degenerate points is an error, not a number).
//
// Convention for the standard errors (documented in docs/calibration-output.md):
// the covariance is ceres::Covariance of the problem, and
// - without per-point sigmas it is scaled by s^2 = rss / (n - p) (the noise is
//   estimated from the scatter); with n == p the standard errors are NaN (null);
// - with per-point sigmas (across-run fits: each point's own standard error) the
//   sigmas are taken as absolute and the covariance is inflated by the Birge ratio
//   max(1, chi2 / (n - p)) (as the PDG does), so scatter beyond the quoted errors
//   is never hidden and the quoted errors are never shrunk.
// Optional shared error sources (a quantity such as c0* subtracted from several
// points) make the point errors correlated; the fit is then generalised least
// squares (residuals whitened by the full error covariance), so both the
// estimate and its chi-square account for them.
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "calibrate/fit_result.hpp"

namespace ws::calib {

/// A shared error source: point i carries sensitivity[i] * (error of the source).
struct SharedError {
  std::vector<double> sensitivity;
  double sigma = 0.0;
};

/// Linear model y_i = sum_j p_j X_ij. `what` names the law in error messages.
/// X is n x p row-major; sigma empty or n positive values (weights 1/sigma^2).
/// Throws InputError for fewer points than parameters, non-finite data, or a
/// degenerate design (e.g. all x equal).
FitResult fit_linear(const std::string& what, const std::vector<std::string>& names,
                     const std::vector<double>& X, const std::vector<double>& y,
                     const std::vector<double>& sigma = {}, const LossSpec& loss = {},
                     const std::vector<SharedError>& shared = {});

/// y = slope x + intercept.
FitResult fit_line(const std::string& what, const std::string& slope, const std::string& intercept,
                   const std::vector<double>& x, const std::vector<double>& y,
                   const std::vector<double>& sigma = {}, const LossSpec& loss = {},
                   const std::vector<SharedError>& shared = {});

/// y = b x^alpha with b = exp(k), fitted in y (not in ln y, which would bias the
/// fit for noisy small y). Parameters "alpha", "k", "b" (b last, derived: its
/// standard error is b * stderr(k)). Needs x > 0.
/// `names` renames (alpha, k, b). Residuals are whitened by the error covariance
/// (sigma and shared errors), as in fit_linear.
FitResult fit_power_law(const std::string& what, const std::vector<double>& x, const std::vector<double>& y,
                        const std::vector<double>& sigma,
                        const std::array<std::string, 3>& names = {"alpha", "k", "b"},
                        const std::vector<SharedError>& shared = {});

/// y = slope x (a line through the origin).
FitResult fit_proportional(const std::string& what, const std::string& slope, const std::vector<double>& x,
                           const std::vector<double>& y, const std::vector<double>& sigma = {},
                           const std::vector<SharedError>& shared = {});

/// Inverse-variance weighted mean. Standard error: 1/sqrt(sum w), inflated by
/// sqrt(max(1, chi2/(n-1))) when n > 1 (same convention as the weighted fits).
struct WeightedMean {
  double value = 0.0;
  double se = 0.0;
  double chi2_red = 0.0;  ///< NaN for n == 1
  std::size_t n = 0;
};
WeightedMean weighted_mean(const std::string& what, const std::vector<double>& values,
                           const std::vector<double>& sigma);

/// Throw InputError naming `what` if any value is not finite.
void require_finite(const std::string& what, const std::vector<double>& v);

}  // namespace ws::calib
