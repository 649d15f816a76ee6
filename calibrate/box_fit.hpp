// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// E8 fitted directly to shear-box runs (docs/shear-box.md, §10.1): each box run gives one point,
// its steady (P*, tau*) with block-averaged errors (E41, E55); no band, no kernel, no window.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibrate/least_squares.hpp"

namespace ws::calib {

struct BoxPoint {
  std::string run;
  double p_star = 0, p_star_se = 0, tau_star = 0, tau_star_se = 0;  ///< in f_g/d_p^2 (E19)
  double inertial_number = 0, mu_eff = 0, mu_eff_se = 0;
  std::string model;  ///< contact.model
};

/// The steady point of a shear-box run file (InputError for another scene or an incomplete file).
BoxPoint read_box_point(const std::filesystem::path& run);

struct BoxYield {
  double mu = 0, mu_se = 0, c = 0, c_se = 0;
  FitResult fit;
  std::vector<BoxPoint> points;
};
/// tau* = mu P* + c* (E8) over the points, weighted by the effective error
/// sqrt(se_tau^2 + mu^2 se_P^2) (mu from an unweighted first fit); the Birge ratio of
/// fit_linear inflates the errors where the scatter exceeds them. InputError below 2 points
/// or for points at one pressure.
BoxYield fit_box_yield(std::vector<BoxPoint> points);

nlohmann::json to_json(const BoxYield& y);

}  // namespace ws::calib
