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
  CellGeometry geometry;
  Scales scales;
  Liquid liquid;
  double torque = 0.0;         ///< steady-state net torque (E9) [N m]
  double torque_stderr = 0.0;  ///< [N m]
  std::optional<double> band_centre;    ///< measured band centre at the highest fitted height [m]
  std::optional<double> band_centre_z;  ///< that height [m]
  std::optional<double> P_avg;          ///< mean pressure in the measured band [Pa]
};

/// Schema "wetshear-calibrate/run/1" (calibrate/run_analysis.cpp): /model/{gamma_N_m, vb_nl,
/// theta_rad}, /scales/{d_p_m, rho_kg_m3, g_m_s2}, /geometry/{R_o_m, R_i_m, R_s_m, H_m},
/// /torque/{mean_N_m, stderr_N_m}, /band/P_avg_Pa, /band/heights[]/{z_m, erf/{fitted, centre_m/value}}.
MeasuredRun parse_run_calibration(const nlohmann::json& doc, const std::string& source);

/// Predict the run's cell with its own geometry, particles and liquid, and compare.
nlohmann::json compare_with_run(const Laws& laws, const MeasuredRun& run, const BandOptions& options = {});

}  // namespace ws::continuum
