// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Pressure from a measured density profile (docs/physics.md §8 option): the coarse-grained
// density of a DEM run file (/fields, docs/run-file.md) averaged over r inside the
// material, integrated from the top: P(z) = g int_z^{z_top} rho(z') dz'.
#include <filesystem>
#include <vector>

#include "continuum/yield_profile.hpp"

namespace ws::continuum {

struct DensityColumn {
  std::vector<double> z;    ///< heights [m], ascending
  std::vector<double> rho;  ///< density averaged over r [kg/m^3]
};

/// Radial average of /fields/density (shape nr x nz) over the cells holding material
/// (density above 5 % of the field's maximum); 0 where a height has none.
DensityColumn read_density_column(const std::filesystem::path& run_file);

/// Yield profile on [0, H] from the column (trapezoid integration, linear extrapolation to z = 0).
YieldProfile measured_yield_profile(const DensityColumn& column, double H, double g, double mu, double c);

}  // namespace ws::continuum
