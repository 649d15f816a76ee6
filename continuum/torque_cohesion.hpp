// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Cohesion from the torque (E52, docs/physics.md §8): the cohesion c_T at which the band
// model's predicted net torque 2 T_band(mu, c) equals a run's measured net torque (E9), for
// the run's mu, measured bulk density and bed height. T_band is the minimum over surfaces of
// a torque affine in c, hence increasing and concave in c: a safeguarded Newton iteration
// from below (the tangent at c = 0) converges monotonically. The derivatives are exact by
// the envelope theorem: dT_band/dc = A, dT_band/dmu = B (band_moments), so the standard
// error propagates the torque's and mu's errors to first order:
//   var(c_T) = (sigma_T / (2 A))^2 + (B / A)^2 var(mu).
#include <nlohmann/json.hpp>

#include "continuum/band_solver.hpp"
#include "continuum/geometry.hpp"

namespace ws::continuum {

struct TorqueCohesionInput {
  CellGeometry geometry;       ///< H = the settled bed height [m]
  double rho_bulk = 0.0;       ///< measured bulk density [kg/m^3]
  double g = 9.81;             ///< [m/s^2]
  double mu = 0.0, mu_se = 0.0;
  double torque_net = 0.0, torque_se = 0.0;  ///< measured net torque (E9) and its standard error [N m]
};

struct TorqueCohesion {
  double c = 0.0;            ///< c_T [Pa]
  double se = 0.0;           ///< its standard error [Pa]
  double dc_dT = 0.0;        ///< [Pa / (N m)]: 1 / (2 A)
  double dc_dmu = 0.0;       ///< [Pa]: -B / A
  double torque_dry = 0.0;   ///< predicted net torque at c = 0 [N m]
  bool extrapolated = false; ///< measured torque below the c = 0 prediction: c_T < 0 from the tangent at 0
  int iterations = 0;        ///< band solves
  BandSolution band;         ///< the band at c_T (at c = 0 when extrapolated)
};

/// Throws InputError for non-positive torque, density or mu, NumericalError when the band
/// model has no solution or the iteration does not converge.
TorqueCohesion invert_torque(const TorqueCohesionInput& in, const BandOptions& options = {});

/// The per-run document of `wetshear-calibrate run` with a "torque_cohesion" section added:
/// c_T beside E8's c* and E16's c_eq, and whether c_T and c* agree within their combined
/// error (with the mu-c* covariance of the yield fit when the document has it). Where the band
/// model has no surface at all (NoBandSurface, BandHitsInnerCylinder) the section says so:
/// status "no band solution", c_T null, the reason in "warning".
nlohmann::json add_torque_cohesion(const nlohmann::json& calib_doc, const std::string& source,
                                   const BandOptions& options = {});

}  // namespace ws::continuum
