// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// docs/physics.md §7.1: the shear band is, at each height z, the set of grid points where
// gammadot >= fraction * (that height's maximum of gammadot); reference 80 %.
#include <cstddef>
#include <vector>

namespace ws::calib {

inline constexpr double kDefaultBandFraction = 0.8;

/// A field on the regular (r, z) grid of the run file, row-major [i_r][i_z].
struct GridField {
  std::vector<double> r, z;  ///< grid coordinates [m]
  std::vector<double> v;     ///< r.size() * z.size() values
  double at(std::size_t ir, std::size_t iz) const { return v[ir * z.size() + iz]; }
};

struct BandHeight {
  std::size_t iz = 0;
  double z = 0.0;           ///< [m]
  double gammadot_max = 0;  ///< [1/s]
  std::size_t ir_max = 0;   ///< r index of the maximum
  std::size_t n_points = 0;
  double r_min = 0, r_max = 0;  ///< extent of the band points at this height [m]
};

struct Band {
  double fraction = kDefaultBandFraction;
  std::vector<std::size_t> ir, iz;   ///< the band's grid points
  std::vector<BandHeight> heights;   ///< heights with flow (max gammadot > 0)
  /// Values of a field (same grid) at the band points.
  std::vector<double> sample(const GridField& f) const;
};

/// Inertial number of the flow at each band point with P > 0 (points with P <= 0 are
/// skipped): I = gammadot d_p / sqrt(P / rho), rho the particle density (GDR MiDi 2004).
/// I << 1e-3 is quasi-static; the rotation rate of a reduced run should keep I small.
std::vector<double> inertial_numbers(const std::vector<double>& gammadot, const std::vector<double>& pressure,
                                     double d_p, double rho);

/// The band criterion against the bulk (docs/physics.md §7.1): a height belongs to the band
/// only if the mean solid fraction of its band points is at least `fraction` times the bulk
/// solid fraction. This removes the rows inside the bottom wall layer and above the free
/// surface, where the coarse-grained density of the free particles falls off.
struct BulkCriterion {
  double fraction = 0.8;     ///< threshold as a fraction of the bulk solid fraction
  double phi_bulk = 0.0;     ///< the bulk solid fraction it is compared with
  std::vector<double> z_excluded, phi_excluded;  ///< heights removed [m] and their mean solid fraction
};

/// Remove the heights (and their points) outside the bulk; throws InputError if none is left.
BulkCriterion restrict_to_bulk(Band& band, const GridField& solid_fraction, double phi_bulk, double fraction);

/// Detect the band in a gammadot field. Throws InputError for a fraction outside
/// (0, 1], NaN in the field, or a field without any flow.
Band detect_band(const GridField& gammadot, double fraction = kDefaultBandFraction);

}  // namespace ws::calib
