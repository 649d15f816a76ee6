// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// `wetshear-calibrate run`: one DEM run file -> shear band, yield law (E8),
// steady-state torque, band pressure, band centre and width, bulk solid fraction.
#include <optional>

#include <nlohmann/json.hpp>

#include "calibrate/least_squares.hpp"
#include "calibrate/run_file.hpp"

namespace ws::calib {

struct RunOptions {
  double band_fraction = 0.8;       ///< docs/physics.md §7.1: 80 % of the height's maximum gammadot
  double p_min = 4.42;              ///< §7.1: P*_min
  LossSpec loss;                    ///< robust loss of the yield fit
  std::optional<double> t_steady;   ///< start of the steady state [s]; default the fields' t_start
  double wall_margin = 2.0;         ///< bulk region: this many d_p away from walls, bottom and the bed height
  double bulk_fraction = 0.8;       ///< band heights need a solid fraction >= this x the bulk's (§7.1)
  /// The shear stress of E8: sqrt(J2) of the deviatoric stress (§6, the default) or the shear the
  /// split-bottom flow carries, sqrt(sigma_rphi^2 + sigma_phiz^2) (`shear`; docs/calibration-output.md).
  enum class Stress { sqrt_j2, shear } stress = Stress::sqrt_j2;
};

/// The document sections every calibration of a run writes, from either scene (the ring's per-run
/// JSON, the shear box's): `model` (the contact parameters, docs/calibration-output.md) and `scales` (§2).
nlohmann::json model_json(const RunParameters& p);
nlohmann::json scales_json(const Scales& s);

/// The per-run JSON document (schema "wetshear-calibrate/run/1", docs/calibration-output.md).
nlohmann::json analyse_run(const RunData& run, const RunOptions& opt = {});

}  // namespace ws::calib
