// SPDX-License-Identifier: GPL-3.0-or-later
#include "calibrate/equivalence.hpp"

#include <fmt/format.h>

#include <cmath>

#include "common/error.hpp"
#include "common/physics/contact.hpp"

namespace ws::calib {

Equivalence equivalence(double gamma, double theta, double vb, const Scales& scales) {
  if (!(gamma >= 0.0) || !std::isfinite(gamma)) throw InputError(fmt::format("--gamma {:g}: must be >= 0 N/m", gamma));
  if (!(vb >= 0.0) || !std::isfinite(vb)) throw InputError(fmt::format("--vb-nl: bridge volume {:g} m^3 must be >= 0", vb));
  if (!(scales.d_p > 0.0)) throw InputError(fmt::format("--diameter {:g}: must be > 0 m", scales.d_p));
  const double d = scales.d_p;
  Equivalence e;
  e.vb = vb;
  e.f_max = physics::bridge_max_force(d, gamma, theta);  // E3 (docs/physics.md) (r = d/2: f_max (2r/d_p) = f_max)
  e.s_c = physics::rupture_distance(vb, theta);          // E4
  e.sc_star = e.s_c / scales.length();
  e.energy = physics::capillary_energy(0.5 * d, vb, theta, e.f_max);  // E7 for E5
  e.energy_star = e.energy / scales.energy();
  e.kc_equal_distance = physics::kc_equal_distance(e.f_max, e.s_c);  // E23: k_c = f_max / S_c
  e.kc_equal_energy = physics::kc_equal_energy(e.f_max, e.energy);   // E24: k_c = f_max^2 / (2E)
  return e;
}

std::string equivalence_csv(double gamma, double theta, const std::vector<double>& vb_nl, const Scales& scales) {
  std::string out = "vb_nl,sc_star,kc_equal_distance,kc_equal_energy,energy_star\n";
  const auto num = [](double v) { return std::isinf(v) ? std::string("inf") : fmt::format("{:.10g}", v); };
  for (double v : vb_nl) {
    const Equivalence e = equivalence(gamma, theta, v * kNanolitre, scales);
    out += fmt::format("{:g},{},{},{},{}\n", v, num(e.sc_star), num(e.kc_equal_distance), num(e.kc_equal_energy),
                       num(e.energy_star));
  }
  return out;
}

}  // namespace ws::calib
