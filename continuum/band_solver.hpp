// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Minimum-torque shear-band surface r_c(z) of the split-bottom cell (docs/physics.md §8).
//
// The band is a surface of revolution r(z), 0 <= z <= H, from the split r(0) = R_s
// to the free surface. It minimises the torque needed to shear the material across
// it with the yield stress tau_y(z) = mu P(z) + c (E8):
//     T[r] = 2 pi int_0^H tau_y(z) r^2 sqrt(1 + r'^2) dz.
// Euler-Lagrange (derivation in docs/continuum.md), in the depth zeta = H - z with
// w = sin(angle to the vertical) = r_zeta / sqrt(1 + r_zeta^2):
//     r_zeta = w / sqrt(1 - w^2),
//     w_zeta = (2 / r) sqrt(1 - w^2) - (tau_zeta / tau) w,
// natural boundary condition at the free surface tau r^2 w = 0, i.e. w = 0 (r'(H) = 0)
// when c > 0, and the regularity condition w ~ zeta / r_c of the singular point when
// tau(H) = 0 (dry). The unknown surface radius r_c = r(H) is found by shooting: CVODE
// integrates from the surface to the bottom, KINSOL solves r(0; r_c) = R_s.
#include <string>
#include <vector>

#include "common/error.hpp"
#include "continuum/geometry.hpp"
#include "continuum/yield_profile.hpp"

namespace ws::continuum {

/// The stationary surface would reach the free surface inside the inner cylinder.
class BandHitsInnerCylinder : public NumericalError {
 public:
  using NumericalError::NumericalError;
};
/// No stationary surface from the split reaches the free surface (the band closes below it).
class NoBandSurface : public NumericalError {
 public:
  using NumericalError::NumericalError;
};

struct BandOptions {
  double rtol = 1e-10;       ///< CVODE relative tolerance (absolute ones scale with R_s and the torque)
  double newton_tol = 1e-10; ///< KINSOL tolerance on |r(0) - R_s| / R_s
  int n_scan = 48;           ///< trial surface radii in (R_i, R_s] that bracket the stationary surfaces
  int n_out = 401;           ///< output points in z (odd: Simpson's rule in the a-posteriori check)
  double check_tol = 1e-6;   ///< relative tolerance of the a-posteriori checks
};

struct BandPoint {
  double z = 0.0;     ///< height [m]
  double r = 0.0;     ///< band centre radius r_c(z) [m]
  double drdz = 0.0;  ///< slope r_c'(z) [1]
  double P = 0.0;     ///< pressure [Pa]
  double tau = 0.0;   ///< yield stress mu P + c [Pa]
};

struct BandSolution {
  double r_surface = 0.0;  ///< r_c(H), band centre at the free surface [m]
  double torque = 0.0;     ///< T[r_c], the torque integrated along the surface [N m]: what the
                           ///< rotating side transmits across it, the outer wall's torque (E9)
  /// The net torque of E9 (outer - inner) this band predicts: twice the surface torque, since
  /// in steady state the static side takes the same torque back (docs/physics.md §8).
  double net_torque() const { return 2.0 * torque; }
  std::vector<BandPoint> profile;  ///< z ascending from 0 to H
  int n_stationary = 0;            ///< stationary surfaces found with R_i < r_c(H) < R_s
  double other_r_surface = 0.0;    ///< the other stationary surface (saddle), 0 if none
  double other_torque = 0.0;       ///< its torque [N m], 0 if none
  long newton_iterations = 0;      ///< KINSOL iterations of the accepted root
  bool bisected = false;           ///< Newton stalled and the root was bisected to newton_tol instead
  // A-posteriori checks (against exact or independent results), all relative:
  double bc_residual = 0.0;        ///< |r(0) - R_s| / R_s
  double integral_residual = 0.0;  ///< E-L first integral: tau r^2 w |_bottom = int 2 tau r / sqrt(1-w^2) dzeta
  double exact_residual = -1.0;    ///< uniform tau only: |r_c - exact| / R_s and Beltrami invariant; -1 otherwise
};

/// Solve for the minimum-torque band; throws BandHitsInnerCylinder / NoBandSurface when
/// no admissible surface exists, NumericalError when a solver or a check fails.
BandSolution solve_band(const YieldProfile& yield, const CellGeometry& geometry, const BandOptions& options = {});

/// Moments of the solved surface: A = 2 pi int r^2 sqrt(1 + r'^2) dz [m^3] and
/// B = 2 pi int P r^2 sqrt(1 + r'^2) dz [Pa m^3], so that T_band = mu B + c A. By the envelope
/// theorem (the band minimises T), dT_band/dc = A and dT_band/dmu = B at fixed P (E52,
/// docs/physics.md). Simpson's rule on the output grid.
struct BandMoments {
  double area_moment = 0.0;      ///< A [m^3]
  double pressure_moment = 0.0;  ///< B [Pa m^3]
};
BandMoments band_moments(const BandSolution& band);

/// One shot from the free surface at radius r_surface down to z = 0: returns r(0) [m].
double shoot_bottom_radius(const YieldProfile& yield, const CellGeometry& geometry, const BandOptions& options,
                           double r_surface);

/// Exact band for a uniform yield stress (mu = 0): Beltrami's identity r^2 / sqrt(1 + r'^2) = r_c^2
/// gives H = r_c int_1^{R_s/r_c} dx / sqrt(x^4 - 1) = r_c F(arccos(r_c/R_s), 1/sqrt 2) / sqrt 2.
/// Returns the larger root r_c (the minimum); throws NoBandSurface if H is too large.
double uniform_band_surface_radius(double R_s, double H);

/// Torque of the exact uniform-tau band: T = 2 pi tau int_{r_c}^{R_s} r^4 / (r_c^2 sqrt(r^4/r_c^4 - 1)) dr.
double uniform_band_torque(double R_s, double r_c, double tau);

}  // namespace ws::continuum
