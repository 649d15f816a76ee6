// SPDX-License-Identifier: GPL-3.0-or-later
#include "calibrate/band_profile.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>

#include "calibrate/ceres_report.hpp"
#include "calibrate/least_squares.hpp"
#include "common/error.hpp"

namespace ws::calib {

namespace {

/// Fenistein & van Hecke: omega(r) = (A/2) (1 + erf((r - R_c)/W)).
struct ErfResidual {
  double r, omega;
  template <typename T>
  bool operator()(const T* const p, T* res) const {
    using std::erf;
    res[0] = T(omega) - p[0] * T(0.5) * (T(1.0) + erf((T(r) - p[1]) / p[2]));
    return true;
  }
};

}  // namespace

std::vector<BandProfile> fit_band_profiles(const GridField& omega, const Band& band) {
  require_finite("fields/omega", omega.v);
  std::vector<BandProfile> out;
  const std::size_t nr = omega.r.size();
  const double dr = nr > 1 ? (omega.r.back() - omega.r.front()) / static_cast<double>(nr - 1) : 1.0;
  for (const auto& h : band.heights) {
    BandProfile bp;
    bp.iz = h.iz;
    bp.z = h.z;
    bp.n_points = nr;
    double amax = 0.0;
    for (std::size_t ir = 0; ir < nr; ++ir) amax = std::max(amax, std::abs(omega.at(ir, h.iz)));
    if (nr < 4 || amax == 0.0) {
      bp.reason = nr < 4 ? "fewer than 4 radial points" : "omega is zero at this height";
      out.push_back(bp);
      continue;
    }
    const double sign = omega.at(nr - 1, h.iz) >= 0.0 ? 1.0 : -1.0;
    double p[3] = {sign * amax, omega.r[h.ir_max], std::max(0.5 * (h.r_max - h.r_min), dr)};
    ceres::Problem problem;
    for (std::size_t ir = 0; ir < nr; ++ir)
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<ErfResidual, 1, 3>(new ErfResidual{omega.r[ir], omega.at(ir, h.iz)}),
                               nullptr, p);
    problem.SetParameterLowerBound(p, 2, 1e-3 * dr);
    try {
      const FitResult f = solve_and_report("band profile", problem, {{p, {"A", "R_c", "W"}}}, nr);
      bp.fitted = true;
      bp.amplitude = f.params[0].value;
      bp.amplitude_se = f.params[0].se;
      bp.centre = f.params[1].value;
      bp.centre_se = f.params[1].se;
      bp.width = f.params[2].value;
      bp.width_se = f.params[2].se;
      bp.rms = f.rms;
      if (bp.centre < omega.r.front() || bp.centre > omega.r.back()) {
        bp.fitted = false;
        bp.reason = "fitted centre outside the grid";
      }
    } catch (const NumericalError& e) {
      bp.reason = e.what();
    }
    out.push_back(bp);
  }
  return out;
}

}  // namespace ws::calib
