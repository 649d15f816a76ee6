// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// What the across-run laws (calibrate/laws.hpp) and the replicas' merge (calibrate/replicas.hpp)
// read from one per-run document: the run's model, its fitted mu and cohesion on the chosen basis,
// its torque, band pressure, geometry and scales (docs/calibration-output.md).
#include <cmath>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "calibrate/run_file.hpp"

namespace ws::calib {

/// What the laws need from one per-run document (all * quantities as in §2).
struct RunSummary {
  std::string source;  ///< the per-run JSON (or a label in tests)
  std::string family;  ///< dry, liquid, linear or linear:<equivalence>
  double gamma = 0, gamma_star = 0, sc_star = 0, vb_nl = 0, energy_star = 0, f_max = 0;
  double mu = 0, mu_se = 0, c = 0, c_se = 0;
  double torque = 0, torque_se = 0;  ///< steady-state T_z*
  double p_avg = 0;                  ///< P_avg* in the band
  double solid_fraction = 0;
  double M_star = 0;                 ///< E15 at this run's bed height, / d_p^3
  /// Torque basis only: dc_T*/dmu of the band model (E52) and c_T*'s error from the torque
  /// alone; the laws move every c_T* to the macroscopic mu with them (see fit_laws).
  double c_dmu = 0, c_se_torque = 0;
  /// Torque basis: why c_T is not defined for this run (its document's torque_cohesion status is
  /// "no band solution"; c, c_se NaN), else empty. A law offered a NaN point of it leaves it out
  /// with this reason.
  std::string c_undefined;
  /// E8's covariance (mu, c*) of the run's own fit, for E8's intercept at another fixed mu
  /// (c_star_at_mu); NaN where the per-run document has none.
  double cov_mu_mu = NAN, cov_mu_c = NAN, cov_c_c = NAN;
  /// E8 refitted with its slope fixed at mu0: c*(mu0) = c* + (mu - mu0) P_w*, with P_w* = -cov(mu, c*) /
  /// var(mu) the weighted mean P* of the band points (exact for the linear fit), and the conditional
  /// error sqrt(var(c*) - cov(mu, c*)^2 / var(mu)). Yield basis only (the torque basis moves c_T* itself).
  std::pair<double, double> c_star_at_mu(double mu0) const;
  bool torque_basis = false;
  /// A shear-box point (schema wetshear-calibrate/box/1, docs/shear-box.md): E8 from the box's steady
  /// (P*, tau*) at several pressures; no torque, band or cell (torque, p_avg, M_star, H_bed NaN).
  bool box = false;
  physics::CellGeometry geometry;  ///< H the nominal fill height
  double H_bed = 0;                ///< the run's settled bed height [m]
  Scales scales;
};

/// a and b equal to 1e-9 relative: runs of one geometry, scales or parameter point.
bool nearly_equal(double a, double b);

/// The cohesion the laws are fitted on: E8's intercept c* (`yield`) or the cohesion from the
/// torque through the band model, c_T* (`torque`, E52; the document needs the
/// torque_cohesion section of `wetshear-continuum invert`).
enum class CohesionBasis { yield, torque };
CohesionBasis parse_basis(const std::string& text);
const char* basis_name(CohesionBasis b);

/// Read the fields the laws use from a per-run document (`wetshear-calibrate run`, or `box` on the
/// yield basis: the torque basis is refused for box documents); InputError naming the file and key.
RunSummary summary_from_json(const nlohmann::json& doc, const std::string& source,
                             CohesionBasis basis = CohesionBasis::yield);

}  // namespace ws::calib
