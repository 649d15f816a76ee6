// SPDX-License-Identifier: GPL-3.0-or-later
#include "calibrate/ceres_report.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/error.hpp"

namespace ws::calib {

namespace {

/// Scale-free first-order optimality: |J_j . r| <= 1e-7 |J_j| |r| for every column j.
bool stationary(ceres::Problem& problem) {
  ceres::Problem::EvaluateOptions eo;
  std::vector<double> res;
  ceres::CRSMatrix J;
  problem.Evaluate(eo, nullptr, &res, nullptr, &J);
  std::vector<double> dot(static_cast<std::size_t>(J.num_cols), 0.0), norm2(dot.size(), 0.0);
  double rr = 0.0;
  for (double v : res) rr += v * v;
  for (int i = 0; i < J.num_rows; ++i)
    for (int k = J.rows[static_cast<std::size_t>(i)]; k < J.rows[static_cast<std::size_t>(i) + 1]; ++k) {
      const auto c = static_cast<std::size_t>(J.cols[static_cast<std::size_t>(k)]);
      const double v = J.values[static_cast<std::size_t>(k)];
      dot[c] += v * res[static_cast<std::size_t>(i)];
      norm2[c] += v * v;
    }
  for (std::size_t c = 0; c < dot.size(); ++c)
    if (std::abs(dot[c]) > 1e-7 * std::sqrt(norm2[c] * rr)) return false;
  return true;
}

}  // namespace

FitResult solve_and_report(const std::string& what, ceres::Problem& problem, const std::vector<Block>& blocks,
                           std::size_t n_points, bool weighted) {
  ceres::Solver::Options opt;
  opt.linear_solver_type = ceres::DENSE_QR;
  opt.logging_type = ceres::SILENT;
  opt.minimizer_progress_to_stdout = false;
  opt.function_tolerance = 1e-15;
  opt.parameter_tolerance = 1e-15;
  opt.gradient_tolerance = 1e-16;
  opt.max_num_iterations = 200;
  opt.num_threads = 1;
  ceres::Solver::Summary summary;
  ceres::Solve(opt, &problem, &summary);
  // With tolerances near machine precision a converged problem can end with "consecutive
  // invalid steps": no step lowers the cost in floating point any more. That is convergence
  // when the residual is orthogonal to every Jacobian column (a stationary point).
  const bool stalled_at_minimum = summary.termination_type == ceres::FAILURE &&
                                  summary.message.find("invalid steps") != std::string::npos && stationary(problem);
  if (!summary.IsSolutionUsable() && !stalled_at_minimum)
    throw NumericalError(fmt::format("{}: the Ceres solver failed: {}", what, summary.message));

  FitResult r;
  r.n_points = n_points;
  std::size_t p = 0;
  for (const auto& b : blocks) p += b.second.size();
  r.dof = n_points > p ? n_points - p : 0;

  ceres::Problem::EvaluateOptions eo;
  eo.apply_loss_function = false;
  std::vector<double> res;
  problem.Evaluate(eo, nullptr, &res, nullptr, nullptr);
  for (double v : res) r.rss += v * v;
  r.rms = n_points > 0 ? std::sqrt(r.rss / static_cast<double>(n_points)) : 0.0;

  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.num_threads = 1;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> pairs;
  for (std::size_t a = 0; a < blocks.size(); ++a)
    for (std::size_t b = a; b < blocks.size(); ++b) pairs.emplace_back(blocks[a].first, blocks[b].first);
  if (!cov.Compute(pairs, &problem))
    throw NumericalError(fmt::format("{}: the covariance is singular (parameters not determined by the data)", what));

  // Unweighted: the noise level is estimated from the residual, s^2 = rss / dof.
  // Weighted (PDG): the given sigmas are absolute, inflated by the Birge ratio when chi2/dof > 1.
  const double chi2_red = r.dof > 0 ? r.rss / static_cast<double>(r.dof) : std::numeric_limits<double>::quiet_NaN();
  const double scale = weighted ? (r.dof > 0 ? std::max(1.0, chi2_red) : 1.0) : chi2_red;
  r.covariance.assign(p * p, 0.0);
  std::size_t oa = 0;
  for (std::size_t a = 0; a < blocks.size(); ++a) {
    const std::size_t na = blocks[a].second.size();
    std::size_t ob = 0;
    for (std::size_t b = 0; b < blocks.size(); ++b) {
      const std::size_t nb = blocks[b].second.size();
      std::vector<double> c(na * nb);
      if (b >= a) {
        cov.GetCovarianceBlock(blocks[a].first, blocks[b].first, c.data());
        for (std::size_t i = 0; i < na; ++i)
          for (std::size_t j = 0; j < nb; ++j) r.covariance[(oa + i) * p + ob + j] = scale * c[i * nb + j];
      } else {
        for (std::size_t i = 0; i < na; ++i)
          for (std::size_t j = 0; j < nb; ++j) r.covariance[(oa + i) * p + ob + j] = r.covariance[(ob + j) * p + oa + i];
      }
      ob += nb;
    }
    oa += na;
  }
  std::size_t k = 0;
  for (const auto& b : blocks)
    for (std::size_t i = 0; i < b.second.size(); ++i, ++k)
      r.params.push_back({b.second[i], b.first[i], std::sqrt(r.covariance[k * p + k])});
  return r;
}

ceres::LossFunction* make_loss(const LossSpec& loss) {
  switch (loss.kind) {
    case LossSpec::Kind::Huber: return new ceres::HuberLoss(loss.scale);
    case LossSpec::Kind::Cauchy: return new ceres::CauchyLoss(loss.scale);
    case LossSpec::Kind::None: break;
  }
  return nullptr;
}

}  // namespace ws::calib
