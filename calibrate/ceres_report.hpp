// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Shared Ceres plumbing: solve a problem quietly and turn ceres::Covariance into
// standard errors (scaled as least_squares.hpp describes).
#include <string>
#include <utility>
#include <vector>

#include "calibrate/fit_result.hpp"

namespace ceres {
class Problem;
class LossFunction;
}  // namespace ceres

namespace ws::calib {

/// One parameter block and the names of its entries.
using Block = std::pair<double*, std::vector<std::string>>;

/// Solve (tight tolerances, silent), evaluate the residual without the robust
/// loss, compute the covariance of all blocks. Throws NumericalError if the
/// solver fails or the covariance is singular.
/// weighted: the residuals are divided by given per-point sigmas (covariance scaled by
/// max(1, rss/dof)); otherwise unweighted (scaled by rss/dof, NaN without dof).
FitResult solve_and_report(const std::string& what, ceres::Problem& problem, const std::vector<Block>& blocks,
                           std::size_t n_points, bool weighted = false);

/// nullptr for LossSpec::Kind::None; ownership passes to the problem.
ceres::LossFunction* make_loss(const LossSpec& loss);

}  // namespace ws::calib
