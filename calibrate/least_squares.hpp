#pragma once
// Least-squares fits with Ceres and their uncertainties (SPEC §7: every fit
// reports its parameters with standard errors, the number of points and its
// residual; a fit on too few or degenerate points is an error, not a number).
//
// Convention for the standard errors (documented in docs/calibration-output.md):
// the covariance is ceres::Covariance of the (weighted) problem, scaled by the
// reduced chi-square rss / (n - p) ("unknown variance": the sigmas act as relative
// weights). With n == p there are no degrees of freedom and the standard errors
// are NaN (reported as null). Optional shared error sources (a quantity such as
// c0* subtracted from several points) add their propagated covariance on top.
#include <cstddef>
#include <string>
#include <vector>

namespace ws::calib {

/// Optional robust loss (STYLE.md point 11: a one-line switch).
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
  const Estimate& operator[](const std::string& name) const;
};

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

/// y = slope x (a line through the origin).
FitResult fit_proportional(const std::string& what, const std::string& slope, const std::vector<double>& x,
                           const std::vector<double>& y, const std::vector<double>& sigma = {},
                           const std::vector<SharedError>& shared = {});

/// Inverse-variance weighted mean. Standard error: 1/sqrt(sum w), scaled by
/// sqrt(chi2/(n-1)) when n > 1 (same convention as the fits).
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
