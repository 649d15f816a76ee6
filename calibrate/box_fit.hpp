// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// E8 fitted directly to shear-box runs (docs/shear-box.md, §10.1): each box run gives one point,
// its steady (P*, tau*) with block-averaged errors (E41, E55); no band, no kernel, no window.
// The runs of one fit are one parameter point (the same contact model and parameters at several
// prescribed pressures); its document (schema "wetshear-calibrate/box/1") carries what
// `wetshear-calibrate laws` reads of a point: the model, the scales and E8 with its covariance.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "calibrate/least_squares.hpp"
#include "calibrate/run_file.hpp"

namespace ws::calib {

struct BoxPoint {
  std::string run;
  RunParameters par;  ///< the contact model and scales (read_contact_parameters); no cell
  double p_star = 0, p_star_se = 0, tau_star = 0, tau_star_se = 0;  ///< in f_g/d_p^2 (E19)
  double inertial_number = 0, mu_eff = 0, mu_eff_se = 0;
  double solid_fraction = 0, solid_fraction_se = 0, coordination = 0, n_bridges = 0;  ///< steady means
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
/// fit_linear inflates the errors where the scatter exceeds them. InputError below 2 points,
/// for points at one pressure, and for points of different contact parameters or scales (one
/// fit is one parameter point of the laws).
BoxYield fit_box_yield(std::vector<BoxPoint> points);

/// The document of `wetshear-calibrate box` (docs/shear-box.md): schema, model, scales, yield (E8
/// with its covariance and residual), the mean steady solid fraction, the points; every run path
/// relative to the folder of `out`, the document's own path (docs/calibration-output.md, "Paths").
nlohmann::json box_document(const BoxYield& y, const std::filesystem::path& out);

}  // namespace ws::calib
