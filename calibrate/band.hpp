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

/// Detect the band in a gammadot field. Throws InputError for a fraction outside
/// (0, 1], NaN in the field, or a field without any flow.
Band detect_band(const GridField& gammadot, double fraction = kDefaultBandFraction);

}  // namespace ws::calib
