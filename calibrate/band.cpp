// SPDX-License-Identifier: GPL-3.0-or-later
#include "calibrate/band.hpp"

#include <fmt/format.h>

#include <cmath>

#include "calibrate/least_squares.hpp"
#include "common/error.hpp"

namespace ws::calib {

std::vector<double> Band::sample(const GridField& f) const {
  std::vector<double> out;
  out.reserve(ir.size());
  for (std::size_t k = 0; k < ir.size(); ++k) out.push_back(f.at(ir[k], iz[k]));
  return out;
}

Band detect_band(const GridField& gd, double fraction) {
  if (!(fraction > 0.0 && fraction <= 1.0))
    throw InputError(fmt::format("band fraction {:g} outside (0, 1]", fraction));
  if (gd.v.size() != gd.r.size() * gd.z.size())
    throw InputError(fmt::format("fields/gammadot has {} values for a {} x {} grid", gd.v.size(), gd.r.size(), gd.z.size()));
  require_finite("fields/gammadot", gd.v);
  Band b;
  b.fraction = fraction;
  for (std::size_t iz = 0; iz < gd.z.size(); ++iz) {
    BandHeight h;
    h.iz = iz;
    h.z = gd.z[iz];
    for (std::size_t ir = 0; ir < gd.r.size(); ++ir)
      if (gd.at(ir, iz) > h.gammadot_max) {
        h.gammadot_max = gd.at(ir, iz);
        h.ir_max = ir;
      }
    if (!(h.gammadot_max > 0.0)) continue;  // no flow at this height (e.g. above the free surface)
    const double threshold = fraction * h.gammadot_max;  // docs/physics.md §7.1: 80 % of this height's maximum
    h.r_min = gd.r[h.ir_max];
    h.r_max = gd.r[h.ir_max];
    for (std::size_t ir = 0; ir < gd.r.size(); ++ir)
      if (gd.at(ir, iz) >= threshold) {
        b.ir.push_back(ir);
        b.iz.push_back(iz);
        ++h.n_points;
        h.r_min = std::min(h.r_min, gd.r[ir]);
        h.r_max = std::max(h.r_max, gd.r[ir]);
      }
    b.heights.push_back(h);
  }
  if (b.heights.empty()) throw InputError("fields/gammadot: no flow anywhere (gammadot <= 0 at every point), no shear band");
  return b;
}

BulkCriterion restrict_to_bulk(Band& band, const GridField& phi, double phi_bulk, double fraction) {
  if (!(fraction >= 0.0 && fraction <= 1.0))
    throw InputError(fmt::format("band bulk fraction {:g} outside [0, 1]", fraction));
  if (!(phi_bulk > 0.0)) throw InputError(fmt::format("bulk solid fraction {:g}: must be > 0", phi_bulk));
  BulkCriterion crit;
  crit.fraction = fraction;
  crit.phi_bulk = phi_bulk;
  Band kept;
  kept.fraction = band.fraction;
  for (const auto& h : band.heights) {
    double sum = 0.0;
    std::size_t n = 0;
    std::vector<std::size_t> points;
    for (std::size_t k = 0; k < band.ir.size(); ++k)
      if (band.iz[k] == h.iz) {
        sum += phi.at(band.ir[k], band.iz[k]);
        ++n;
        points.push_back(k);
      }
    const double mean = n ? sum / static_cast<double>(n) : 0.0;
    if (mean < fraction * phi_bulk) {  // docs/physics.md §7.1: outside the bulk
      crit.z_excluded.push_back(h.z);
      crit.phi_excluded.push_back(mean);
      continue;
    }
    kept.heights.push_back(h);
    for (std::size_t k : points) {
      kept.ir.push_back(band.ir[k]);
      kept.iz.push_back(band.iz[k]);
    }
  }
  if (kept.heights.empty())
    throw InputError(fmt::format("no band height has a solid fraction above {:g} x the bulk's {:g}", fraction, phi_bulk));
  band = std::move(kept);
  return crit;
}

std::vector<double> inertial_numbers(const std::vector<double>& gammadot, const std::vector<double>& pressure,
                                     double d_p, double rho) {
  std::vector<double> out;
  for (std::size_t k = 0; k < gammadot.size() && k < pressure.size(); ++k)
    if (pressure[k] > 0.0) out.push_back(gammadot[k] * d_p / std::sqrt(pressure[k] / rho));  // I = gammadot d / sqrt(P/rho)
  return out;
}

}  // namespace ws::calib
