// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// JSON documents written atomically (temporary file + rename) and read back
// with errors that name the file.
#include <filesystem>

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "calibrate/fit_result.hpp"
#include "common/files.hpp"

namespace ws::calib {

using ws::read_json;          // common/files.hpp
using ws::write_json_atomic;  // common/files.hpp

/// A number, or null when not finite (JSON has no NaN / inf).
nlohmann::json number(double v);

/// A fit's parameter covariance (p x p row-major, for the first p names) as
/// {"parameters", "matrix", "correlation"}, null when the sizes do not match.
nlohmann::json covariance_json(const std::vector<std::string>& names, const std::vector<double>& C);

/// {"value", "stderr"}, each a number() (null when not finite).
nlohmann::json estimate_json(double value, double se);

/// rss, rms and dof of a fit, with the reduced chi-square chi2/dof of the weighted residuals and the
/// Birge factor sqrt(max(1, chi2_red)) by which its standard errors are already inflated
/// (calibrate/least_squares.hpp; docs/calibration-output.md).
nlohmann::json residual_json(const FitResult& f);

/// E8's parameter covariance (fit parameters "mu", "c"): covariance_json as (mu, c_star) plus mu_mu,
/// mu_c_star, c_star_c_star and correlation_mu_c_star, which `laws` reads; null without a 2 x 2 matrix.
nlohmann::json yield_covariance_json(const FitResult& f);

}  // namespace ws::calib
