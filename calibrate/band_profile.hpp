// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Band centre and width per height from the angular velocity (Fenistein & van
// Hecke): omega(r) = (A / 2) [1 + erf((r - R_c) / W)], fitted at each height.
#include <string>
#include <vector>

#include "calibrate/band.hpp"

namespace ws::calib {

struct BandProfile {
  std::size_t iz = 0;
  double z = 0.0;
  bool fitted = false;
  std::string reason;  ///< why not fitted
  double centre = 0, centre_se = 0;  ///< R_c [m]
  double width = 0, width_se = 0;    ///< W [m]
  double amplitude = 0, amplitude_se = 0;  ///< A [rad/s]
  std::size_t n_points = 0;
  double rms = 0;  ///< [rad/s]
};

/// Fit the erf profile at every height of the band (starting from its maximum
/// of gammadot). A height whose fit fails is reported with fitted = false.
std::vector<BandProfile> fit_band_profiles(const GridField& omega, const Band& band);

}  // namespace ws::calib
