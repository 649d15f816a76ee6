// SPDX-License-Identifier: GPL-3.0-or-later
#include "continuum/yield_profile.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "common/error.hpp"

namespace ws::continuum {

YieldProfile::YieldProfile(std::vector<double> zeta, std::vector<double> p, double mu, double c)
    : zeta_(std::move(zeta)), p_(std::move(p)), mu_(mu), c_(c) {
  if (zeta_.size() < 2 || zeta_.size() != p_.size())
    throw InputError(fmt::format("pressure profile: need >= 2 nodes with one value each (got {} depths, {} values)",
                                 zeta_.size(), p_.size()));
  if (zeta_.front() != 0.0) throw InputError("pressure profile: the first depth must be 0 (the free surface)");
  for (std::size_t k = 1; k < zeta_.size(); ++k)
    if (!(zeta_[k] > zeta_[k - 1])) throw InputError("pressure profile: depths must increase strictly");
  for (double v : p_)
    if (!(v >= 0.0) || !std::isfinite(v)) throw InputError(fmt::format("pressure profile: P = {} Pa is not >= 0", v));
  if (!(mu_ >= 0.0) || !std::isfinite(mu_)) throw InputError(fmt::format("friction mu = {} must be >= 0", mu_));
  if (!(c_ >= 0.0) || !std::isfinite(c_)) throw InputError(fmt::format("cohesion c = {} Pa must be >= 0", c_));
  if (tau_max() <= 0.0) throw InputError("yield stress mu P + c vanishes everywhere: no band to predict");
}

YieldProfile YieldProfile::hydrostatic(double rho_bulk, double g, double H, double mu, double c) {
  if (!(rho_bulk > 0.0) || !(g > 0.0) || !(H > 0.0))
    throw InputError(fmt::format("hydrostatic pressure: rho_bulk = {}, g = {}, H = {} must be > 0", rho_bulk, g, H));
  return YieldProfile({0.0, H}, {0.0, rho_bulk * g * H}, mu, c);  // docs/physics.md §8: P = rho_bulk g (H - z)
}

YieldProfile YieldProfile::tabulated(std::vector<double> zeta, std::vector<double> pressure, double mu, double c) {
  return YieldProfile(std::move(zeta), std::move(pressure), mu, c);
}

std::size_t YieldProfile::segment(double zeta) const {
  const auto it = std::upper_bound(zeta_.begin(), zeta_.end(), zeta);
  const auto k = static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - zeta_.begin(), 1));
  return std::min(k, zeta_.size() - 1) - 1;  // segment [k, k+1]
}

double YieldProfile::pressure_depth(double zeta) const {
  const std::size_t k = segment(zeta);
  const double t = (zeta - zeta_[k]) / (zeta_[k + 1] - zeta_[k]);
  return std::max(0.0, p_[k] + t * (p_[k + 1] - p_[k]));
}

double YieldProfile::dtau_depth(double zeta) const {
  const std::size_t k = segment(zeta);
  return mu_ * (p_[k + 1] - p_[k]) / (zeta_[k + 1] - zeta_[k]);
}

double YieldProfile::tau_integral_depth(double zeta) const {
  double s = 0.0;
  for (std::size_t k = 0; k + 1 < zeta_.size() && zeta_[k] < zeta; ++k) {
    const double b = std::min(zeta, zeta_[k + 1]);
    s += 0.5 * (tau_depth(zeta_[k]) + tau_depth(b)) * (b - zeta_[k]);
  }
  return s;
}

double YieldProfile::pressure_mean() const {
  double s = 0.0;
  for (std::size_t k = 0; k + 1 < zeta_.size(); ++k) s += 0.5 * (p_[k] + p_[k + 1]) * (zeta_[k + 1] - zeta_[k]);
  return s / H();
}

double YieldProfile::tau_max() const { return mu_ * *std::max_element(p_.begin(), p_.end()) + c_; }

}  // namespace ws::continuum
