// SPDX-License-Identifier: GPL-3.0-or-later
#include "calibrate/least_squares.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "calibrate/ceres_report.hpp"
#include "common/error.hpp"

namespace ws::calib {

LossSpec LossSpec::parse(const std::string& text) {
  LossSpec s;
  const auto colon = text.find(':');
  const std::string kind = text.substr(0, colon);
  if (kind == "none") {
    s.kind = Kind::None;
  } else if (kind == "huber") {
    s.kind = Kind::Huber;
  } else if (kind == "cauchy") {
    s.kind = Kind::Cauchy;
  } else {
    throw InputError(fmt::format("--loss '{}': expected none, huber[:SCALE] or cauchy[:SCALE]", text));
  }
  if (colon != std::string::npos) {
    try {
      s.scale = std::stod(text.substr(colon + 1));
    } catch (const std::exception&) {
      s.scale = -1.0;
    }
    if (!(s.scale > 0.0) || !std::isfinite(s.scale))
      throw InputError(fmt::format("--loss '{}': the scale after ':' must be a positive number", text));
  }
  return s;
}

std::string LossSpec::to_string() const {
  switch (kind) {
    case Kind::Huber: return fmt::format("huber:{:g}", scale);
    case Kind::Cauchy: return fmt::format("cauchy:{:g}", scale);
    case Kind::None: break;
  }
  return "none";
}

const Estimate& FitResult::operator[](const std::string& name) const {
  for (const auto& p : params)
    if (p.name == name) return p;
  throw std::out_of_range("fit has no parameter '" + name + "'");
}

void require_finite(const std::string& what, const std::vector<double>& v) {
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) throw InputError(fmt::format("{}: value {} is not finite ({})", what, i, v[i]));
}

namespace {

/// Error covariance V = diag(sigma^2) + sum_m s_m^2 k_m k_m^T and its Cholesky factor.
Eigen::LLT<Eigen::MatrixXd> error_covariance(const std::string& what, const std::vector<double>& sigma,
                                             const std::vector<SharedError>& shared, std::size_t n) {
  Eigen::MatrixXd V = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    const double si = sigma.empty() ? 1.0 : sigma[i];
    V(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i)) = si * si;
  }
  for (const auto& sh : shared) {
    if (sh.sensitivity.size() != n) throw std::logic_error(what + ": shared error has the wrong size");
    const Eigen::Map<const Eigen::VectorXd> k(sh.sensitivity.data(), static_cast<Eigen::Index>(n));
    V += sh.sigma * sh.sigma * k * k.transpose();
  }
  Eigen::LLT<Eigen::MatrixXd> llt(V);
  if (llt.info() != Eigen::Success) throw NumericalError(what + ": the error covariance is not positive definite");
  return llt;
}


/// One point of a linear model: r = (y - sum_j p_j x_j) / sigma.
class LinearResidual final : public ceres::CostFunction {
 public:
  LinearResidual(const double* row, std::size_t p, double y, double sigma) : row_(row, row + p), y_(y), inv_(1.0 / sigma) {
    set_num_residuals(1);
    mutable_parameter_block_sizes()->push_back(static_cast<int>(p));
  }
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    double model = 0.0;
    for (std::size_t j = 0; j < row_.size(); ++j) model += params[0][j] * row_[j];
    residuals[0] = (y_ - model) * inv_;
    if (jacobians != nullptr && jacobians[0] != nullptr)
      for (std::size_t j = 0; j < row_.size(); ++j) jacobians[0][j] = -row_[j] * inv_;
    return true;
  }

 private:
  std::vector<double> row_;
  double y_, inv_;
};

}  // namespace

FitResult fit_linear(const std::string& what, const std::vector<std::string>& names, const std::vector<double>& X,
                     const std::vector<double>& y, const std::vector<double>& sigma, const LossSpec& loss,
                     const std::vector<SharedError>& shared) {
  const std::size_t p = names.size(), n = y.size();
  if (X.size() != n * p) throw std::logic_error(what + ": design matrix has the wrong size");
  if (n < p)
    throw InputError(fmt::format("{}: {} point{} for {} parameters (fewer points than parameters)", what, n,
                                 n == 1 ? "" : "s", p));
  require_finite(what + " (x)", X);
  require_finite(what + " (y)", y);
  if (!sigma.empty()) {
    if (sigma.size() != n) throw std::logic_error(what + ": sigma has the wrong size");
    for (std::size_t i = 0; i < n; ++i)
      if (!(sigma[i] > 0.0) || !std::isfinite(sigma[i]))
        throw InputError(fmt::format("{}: uncertainty of point {} is {} (must be positive)", what, i, sigma[i]));
  }
  if (!shared.empty()) {
    // Correlated errors: V = diag(sigma^2) + sum_m s_m^2 k_m k_m^T. Generalised least squares by
    // whitening with the Cholesky factor L of V (V = L L^T): fit L^-1 y = L^-1 X p with unit sigmas.
    const Eigen::LLT<Eigen::MatrixXd> llt = error_covariance(what, sigma, shared, n);
    Eigen::MatrixXd Xw = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        X.data(), static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(p));
    Eigen::VectorXd yw = Eigen::Map<const Eigen::VectorXd>(y.data(), static_cast<Eigen::Index>(n));
    llt.matrixL().solveInPlace(Xw);
    llt.matrixL().solveInPlace(yw);
    std::vector<double> Xv(n * p), yv(yw.data(), yw.data() + n);
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < p; ++j) Xv[i * p + j] = Xw(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
    FitResult r = fit_linear(what, names, Xv, yv, std::vector<double>(n, 1.0), loss);
    r.rss_note = "generalised least squares: residuals whitened by the error covariance";
    return r;
  }
  Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> Xm(
      X.data(), static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(p));
  Eigen::VectorXd w = Eigen::VectorXd::Ones(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < sigma.size(); ++i) w[static_cast<Eigen::Index>(i)] = 1.0 / (sigma[i] * sigma[i]);
  // Degenerate design (e.g. all x equal for a line): rank below p.
  const Eigen::MatrixXd Xw = w.cwiseSqrt().asDiagonal() * Xm;
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Xw);
  qr.setThreshold(1e-10);
  if (static_cast<std::size_t>(qr.rank()) < p)
    throw InputError(fmt::format("{}: degenerate x (all {} points have the same x, or the design has rank {} < {})",
                                 what, n, qr.rank(), p));

  // Start from the weighted least-squares solution; Ceres refines it (and handles the robust loss).
  std::vector<double> theta(p, 0.0);
  {
    const Eigen::VectorXd yw = w.cwiseSqrt().cwiseProduct(Eigen::Map<const Eigen::VectorXd>(y.data(), static_cast<Eigen::Index>(n)));
    const Eigen::VectorXd t0 = qr.solve(yw);
    for (std::size_t j = 0; j < p; ++j) theta[j] = t0[static_cast<Eigen::Index>(j)];
  }
  ceres::Problem problem;
  for (std::size_t i = 0; i < n; ++i)
    problem.AddResidualBlock(new LinearResidual(&X[i * p], p, y[i], sigma.empty() ? 1.0 : sigma[i]), make_loss(loss),
                             theta.data());
  FitResult r = solve_and_report(what, problem, {{theta.data(), names}}, n, !sigma.empty());
  r.loss = loss.to_string();

  return r;
}

FitResult fit_line(const std::string& what, const std::string& slope, const std::string& intercept,
                   const std::vector<double>& x, const std::vector<double>& y, const std::vector<double>& sigma,
                   const LossSpec& loss, const std::vector<SharedError>& shared) {
  std::vector<double> X;
  X.reserve(2 * x.size());
  for (double xi : x) {
    X.push_back(xi);
    X.push_back(1.0);
  }
  return fit_linear(what, {slope, intercept}, X, y, sigma, loss, shared);
}

FitResult fit_proportional(const std::string& what, const std::string& slope, const std::vector<double>& x,
                           const std::vector<double>& y, const std::vector<double>& sigma,
                           const std::vector<SharedError>& shared) {
  bool any = false;
  for (double xi : x) any = any || xi != 0.0;
  if (!x.empty() && !any) throw InputError(fmt::format("{}: degenerate x (all {} points have x = 0)", what, x.size()));
  return fit_linear(what, {slope}, x, y, sigma, {}, shared);
}

namespace {

/// y = exp(k) x^alpha with residuals whitened by the error covariance: r = L^-1 (y - model).
class WhitenedPowerLaw final : public ceres::CostFunction {
 public:
  WhitenedPowerLaw(std::vector<double> x, std::vector<double> y, Eigen::MatrixXd Linv)
      : x_(std::move(x)), y_(std::move(y)), Linv_(std::move(Linv)) {
    set_num_residuals(static_cast<int>(x_.size()));
    mutable_parameter_block_sizes()->push_back(2);
  }
  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const auto n = static_cast<Eigen::Index>(x_.size());
    const double alpha = params[0][0], b = std::exp(params[0][1]);
    Eigen::VectorXd d(n), da(n), dk(n);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double f = b * std::pow(x_[static_cast<std::size_t>(i)], alpha);
      d[i] = y_[static_cast<std::size_t>(i)] - f;
      da[i] = -f * std::log(x_[static_cast<std::size_t>(i)]);  // d(y - f)/d alpha
      dk[i] = -f;                                              // d(y - f)/d k
    }
    Eigen::Map<Eigen::VectorXd>(residuals, n) = Linv_ * d;
    if (jacobians != nullptr && jacobians[0] != nullptr) {
      const Eigen::VectorXd ja = Linv_ * da, jk = Linv_ * dk;
      for (Eigen::Index i = 0; i < n; ++i) {
        jacobians[0][2 * i] = ja[i];
        jacobians[0][2 * i + 1] = jk[i];
      }
    }
    return true;
  }

 private:
  std::vector<double> x_, y_;
  Eigen::MatrixXd Linv_;
};

}  // namespace

FitResult fit_power_law(const std::string& what, const std::vector<double>& x, const std::vector<double>& y,
                        const std::vector<double>& sigma, const std::array<std::string, 3>& names,
                        const std::vector<SharedError>& shared) {
  require_finite(what + " (x)", x);
  require_finite(what + " (y)", y);
  if (x.size() < 2)
    throw InputError(fmt::format("{}: {} point{} for 2 parameters (fewer points than parameters)", what, x.size(),
                                 x.size() == 1 ? "" : "s"));
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!(x[i] > 0.0)) throw InputError(fmt::format("{}: x = {:g} at point {} (a power law needs x > 0)", what, x[i], i));
    if (!(sigma[i] > 0.0) || !std::isfinite(sigma[i]))
      throw InputError(fmt::format("{}: uncertainty of point {} is {} (must be positive)", what, i, sigma[i]));
  }
  // Start from the line in log-log space over the points with y > 0 (this also rejects a single x).
  std::vector<double> lx, ly;
  for (std::size_t i = 0; i < x.size(); ++i)
    if (y[i] > 0.0) {
      lx.push_back(std::log(x[i]));
      ly.push_back(std::log(y[i]));
    }
  if (lx.size() < 2)
    throw InputError(fmt::format("{}: fewer than 2 points with y > 0 (fewer points than parameters)", what));
  const FitResult start = fit_line(what, names[0], names[1], lx, ly);
  double p[2] = {start.params[0].value, start.params[1].value};
  const auto n = static_cast<Eigen::Index>(x.size());
  const Eigen::MatrixXd Linv = error_covariance(what, sigma, shared, x.size()).matrixL().solve(Eigen::MatrixXd::Identity(n, n));
  ceres::Problem problem;
  problem.AddResidualBlock(new WhitenedPowerLaw(x, y, Linv), nullptr, p);
  FitResult r = solve_and_report(what, problem, {{p, {names[0], names[1]}}}, x.size(), true);
  const double b = std::exp(r.params[1].value);
  r.params.push_back({names[2], b, b * r.params[1].se});  // b = exp(k)
  if (!shared.empty()) r.rss_note = "generalised least squares: residuals whitened by the error covariance";
  return r;
}

WeightedMean weighted_mean(const std::string& what, const std::vector<double>& values, const std::vector<double>& sigma) {
  if (values.empty()) throw InputError(what + ": no values to average");
  require_finite(what, values);
  WeightedMean m;
  m.n = values.size();
  double sw = 0.0, swx = 0.0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!(sigma[i] > 0.0) || !std::isfinite(sigma[i]))
      throw InputError(fmt::format("{}: uncertainty of value {} is {} (must be positive)", what, i, sigma[i]));
    const double w = 1.0 / (sigma[i] * sigma[i]);
    sw += w;
    swx += w * values[i];
  }
  m.value = swx / sw;
  m.se = 1.0 / std::sqrt(sw);
  m.chi2_red = std::numeric_limits<double>::quiet_NaN();
  if (m.n > 1) {
    double chi2 = 0.0;
    for (std::size_t i = 0; i < values.size(); ++i) chi2 += std::pow((values[i] - m.value) / sigma[i], 2);
    m.chi2_red = chi2 / static_cast<double>(m.n - 1);
    m.se *= std::sqrt(std::max(1.0, m.chi2_red));
  }
  return m;
}

}  // namespace ws::calib
