// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// docs/physics.md §5.4: the linear irreversible model equivalent to a liquid bridge of
// volume V_b (same maximum force f_max, E3), for equal spheres of diameter d
// (effective radius r = d/2, so f_max (2r/d_p) = f_max).
#include <string>
#include <vector>

#include "common/physics/scaling.hpp"

namespace ws::calib {

struct Equivalence {
  double vb = 0.0;               ///< bridge volume [m^3]
  double f_max = 0.0;            ///< E3 [N]
  double s_c = 0.0;              ///< E4 [m]
  double sc_star = 0.0;          ///< S_c / d
  double kc_equal_distance = 0;  ///< f_max / S_c [N/m] (inf for V_b = 0)
  double kc_equal_energy = 0;    ///< f_max^2 / (2 E) [N/m] (inf for V_b = 0)
  double energy = 0.0;           ///< E7 [J]
  double energy_star = 0.0;      ///< E / (f_g d)
};

/// gamma [N/m], theta [rad], vb [m^3]; scales give d (= d_p) and f_g.
Equivalence equivalence(double gamma, double theta, double vb, const Scales& scales);

/// CSV with header vb_nl,sc_star,kc_equal_distance,kc_equal_energy,energy_star.
std::string equivalence_csv(double gamma, double theta, const std::vector<double>& vb_nl, const Scales& scales);

}  // namespace ws::calib
