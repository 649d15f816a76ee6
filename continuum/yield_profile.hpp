// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Yield stress along the height of the cell, tau_y(z) = mu P(z) + c (E8 (docs/physics.md) / §8).
// P is stored as a piecewise-linear function of the depth zeta = H - z below the
// free surface; the hydrostatic profile (§8) is the exact two-node case.
#include <vector>

namespace ws::continuum {

class YieldProfile {
 public:
  /// §8: hydrostatic P(z) = rho_bulk g (H - z) [Pa].
  static YieldProfile hydrostatic(double rho_bulk, double g, double H, double mu, double c);
  /// P given at depths zeta (ascending, zeta[0] = 0, zeta.back() = H) [m], values [Pa] >= 0.
  static YieldProfile tabulated(std::vector<double> zeta, std::vector<double> pressure, double mu, double c);

  double H() const { return zeta_.back(); }
  double mu() const { return mu_; }
  double c() const { return c_; }
  /// Pressure at height z in [0, H] [Pa].
  double pressure(double z) const { return pressure_depth(H() - z); }
  /// Yield stress mu P + c at height z [Pa].
  double tau(double z) const { return tau_depth(H() - z); }
  double pressure_depth(double zeta) const;
  double tau_depth(double zeta) const { return mu_ * pressure_depth(zeta) + c_; }
  /// d tau / d zeta [Pa/m] (one-sided, from below, at nodes).
  double dtau_depth(double zeta) const;
  /// int_0^zeta tau d zeta' [Pa m] (exact for the piecewise-linear P).
  double tau_integral_depth(double zeta) const;
  /// Height average of P over [0, H] [Pa].
  double pressure_mean() const;
  /// Largest yield stress in the cell [Pa].
  double tau_max() const;

 private:
  YieldProfile(std::vector<double> zeta, std::vector<double> p, double mu, double c);
  std::size_t segment(double zeta) const;
  std::vector<double> zeta_, p_;
  double mu_ = 0.0, c_ = 0.0;
};

}  // namespace ws::continuum
