#include "calibrate/least_squares.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Dense>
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
  FitResult r = solve_and_report(what, problem, {{theta.data(), names}}, n);
  r.loss = loss.to_string();

  // Shared error sources: d theta / d q = -(X'WX)^-1 X'W k  (linear estimator).
  if (!shared.empty()) {
    const Eigen::MatrixXd A = (Xm.transpose() * w.asDiagonal() * Xm).inverse() * Xm.transpose() * w.asDiagonal();
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> C(
        r.covariance.data(), static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(p));
    for (const auto& s : shared) {
      if (s.sensitivity.size() != n) throw std::logic_error(what + ": shared error has the wrong size");
      const Eigen::VectorXd g = A * Eigen::Map<const Eigen::VectorXd>(s.sensitivity.data(), static_cast<Eigen::Index>(n));
      if (r.dof > 0) C += s.sigma * s.sigma * g * g.transpose();
    }
    for (std::size_t j = 0; j < p; ++j) r.params[j].se = std::sqrt(C(static_cast<Eigen::Index>(j), static_cast<Eigen::Index>(j)));
  }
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
    m.se *= std::sqrt(m.chi2_red);
  }
  return m;
}

}  // namespace ws::calib
