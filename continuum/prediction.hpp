// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// One continuum prediction (docs/physics.md §8): pressure, cohesion (E12), torque by the
// geometric factor (E14, E15), the minimum-torque band and its torque, c_eq (E16).
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "continuum/band_solver.hpp"
#include "continuum/density_profile.hpp"
#include "continuum/geometry.hpp"
#include "continuum/laws.hpp"

namespace ws::continuum {

/// A measured density profile (docs/physics.md §8 option) and the run file it was read from.
struct MeasuredDensity {
  DensityColumn column;
  std::string source;
};

struct PredictionCase {
  CellGeometry geometry;
  Scales scales;   ///< of the cell's particles (d_p, rho) and g
  Liquid liquid;
  std::optional<MeasuredDensity> density;  ///< measured profile; hydrostatic when empty
};

struct Prediction {
  PredictionCase input;
  Cohesion cohesion;
  double rho_bulk = 0.0;    ///< solid_fraction * rho [kg/m^3]
  double P_avg = 0.0;       ///< height average of P [Pa]
  double P_bottom = 0.0;    ///< P(0) [Pa]
  GeometryFactor geometry_factor;  ///< E15: M and its boundary parts [m^3]
  double torque_e14 = 0.0;  ///< E14: M (mu P_avg + c) [N m]
  std::optional<BandSolution> band;
  std::string band_error;   ///< why no band, when band is empty
  double c_eq_band = 0.0;   ///< E16 with the band's net torque: 2 T_band / M - mu P_avg [Pa]
};

Prediction predict(const Laws& laws, const PredictionCase& input, const BandOptions& options = {});

/// The case's yield stress mu P(z) + c: hydrostatic P, or from the measured density profile.
YieldProfile yield_profile(const Laws& laws, const PredictionCase& input, const Cohesion& c);

nlohmann::json to_json(const Prediction& p, const Laws& laws);

/// CSV of r_c(z), r_c'(z), P(z) and tau_y(z) (header with units).
std::string band_csv(const Prediction& p);

/// Write text to "<path>.partial-<pid>" and rename it into place.
void write_file_atomic(const std::filesystem::path& path, const std::string& text);

}  // namespace ws::continuum
