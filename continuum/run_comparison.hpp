// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Prediction side by side with a DEM run's measurements (per-run output of
// `wetshear-calibrate run`). The reader of that document is isolated in
// parse_run_calibration() so that it follows docs/calibration-output.md in one place.
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "continuum/prediction.hpp"

namespace ws::continuum {

/// What the continuum comparison needs from one calibrated DEM run.
struct MeasuredRun {
  std::string name;
  CellGeometry geometry;       ///< with H = the settled bed height (E15's H, and the pressure profile's)
  double H_nominal = 0.0;      ///< the scene's nominal fill height [m], reported beside it
  Scales scales;
  Liquid liquid;
  double torque = 0.0;         ///< steady-state net torque (E9: outer - inner) [N m]
  double torque_stderr = 0.0;  ///< [N m]
  /// Each wall group's torque on the material (E9) and their sum, when the document has them.
  std::optional<double> torque_outer, torque_outer_stderr, torque_inner, torque_inner_stderr;
  std::optional<double> band_centre;    ///< measured band centre at the highest fitted height [m]
  std::optional<double> band_centre_z;  ///< that height [m]
  std::optional<double> P_avg;          ///< mean pressure in the measured band [Pa]
};

/// Schema "wetshear-calibrate/run/1" (calibrate/run_analysis.cpp): /model/{gamma_N_m, vb_nl,
/// theta_rad}, /scales/{d_p_m, rho_kg_m3, g_m_s2}, /geometry/{R_o_m, R_i_m, R_s_m, H_m, H_bed_m},
/// /torque/{mean_N_m, stderr_N_m, outer, inner}, /band/P_avg_Pa,
/// /band/heights[]/{z_m, erf/{fitted, centre_m/value}}.
MeasuredRun parse_run_calibration(const nlohmann::json& doc, const std::string& source);

/// Predict the run's cell with its own geometry (at its bed height), particles and liquid, and
/// compare like with like (docs/physics.md §8): E14 and twice the band integral with the net
/// torque, the band integral with the outer wall's torque. The pressure: hydrostatic with the
/// laws' solid fraction when `density` is empty, else that measured profile (`wetshear-continuum
/// predict --density-from`) integrated down from the top.
nlohmann::json compare_with_run(const Laws& laws, const MeasuredRun& run, const BandOptions& options = {},
                                const std::optional<MeasuredDensity>& density = {});

}  // namespace ws::continuum
