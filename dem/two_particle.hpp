// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The two-particle scene (docs/physics.md §10): two equal spheres driven along their line of
// centres through approach, contact (1 % of d overlap) and separation, at constant speed.
// It draws the force-overlap loops of §5 and checks the laws.
#include <algorithm>
#include <string>
#include <vector>

#include "dem/contact/pair.hpp"

namespace ws::dem {

struct TwoParticleOptions {
  std::string model = "liquid";  ///< dry | liquid | linear
  double diameter = 2.2e-3;      ///< [m]
  double density = 2000.0;       ///< [kg/m^3]
  double k = 120.0;              ///< [N/m]
  double gamma0 = 0.5e-3;        ///< [kg/s]
  double vb_nl = 14.0;           ///< bridge volume [nl]
  double gamma = 0.020;          ///< surface tension [N/m]
  double theta_deg = 20.0;       ///< contact angle [deg]
  double kc = 1.0;               ///< linear model adhesive stiffness [N/m] (inf allowed)
  double fmax = -1.0;            ///< linear model f_max [N]; < 0: the liquid f_max (E3) for gamma
  double speed = 1e-4;           ///< relative approach speed [m/s]
  int rows_per_phase = 400;      ///< rows printed per phase (>= 200)
  int substeps_per_phase = 200000;  ///< internal steps per phase (quadrature of E7)
};

struct TwoParticleRow {
  double delta;  ///< overlap [m], positive when touching
  double force;  ///< net normal force on a particle [N], positive repulsive
  bool approach;
};

struct TwoParticleResult {
  std::vector<TwoParticleRow> rows;
  double adhesive_energy = 0.0;  ///< work of the adhesive force from contact to rupture [J] (E7)
  double rupture_distance = 0.0; ///< [m]
  double f_max = 0.0;            ///< adhesive force at contact [N]
};

/// Validates the options (InputError naming the option) and runs the scene on the law they name.
TwoParticleResult run_two_particle(const TwoParticleOptions& o);

/// InputError naming the option where one of the scene's own options (speed, rows, substeps) is off.
void check_two_particle_options(const TwoParticleOptions& o);

/// The scene on any contact law (a Contact<Adhesion>; of the options only those
/// check_two_particle_options checks and the diameter are read): the force-overlap loop and
/// E7's work. f_max: what the result reports as the adhesive force at contact.
template <class Law>
TwoParticleResult run_two_particle(const Law& law, const TwoParticleOptions& o, double f_max) {
  const double d = o.diameter, r = 0.5 * d;
  const double sc = law.range(law::effective_radius(r, r));
  const double s_start = sc > 0.0 ? 2.0 * sc : 0.5 * d;  // start separation
  const double delta_min = -s_start, delta_max = 0.01 * d;
  const int n = o.substeps_per_phase;
  const double path = delta_max - delta_min;
  const double dt = path / o.speed / n;
  const int every = std::max(1, n / o.rows_per_phase);

  TwoParticleResult res;
  res.rupture_distance = sc;
  res.f_max = f_max;
  PairHistory h;
  double work = 0.0, prev_s = 0.0, prev_fa = 0.0;
  bool have_prev = false;
  for (int phase = 0; phase < 2; ++phase) {
    const bool approach = phase == 0;
    for (int k = 0; k <= n; ++k) {
      const double frac = static_cast<double>(k) / n;
      const double delta = approach ? delta_min + frac * path : delta_max - frac * path;
      const double gap = 2.0 * r - delta;  // centre distance
      const double v = 0.5 * o.speed * (approach ? 1.0 : -1.0);  // each sphere moves at half the speed
      const PairState st{{0.5 * gap, 0, 0}, {-v, 0, 0}, {}, r, {-0.5 * gap, 0, 0}, {v, 0, 0}, {}, r};
      const PairResult pr = law.evaluate(st, h, dt);
      if (k % every == 0 || k == n) res.rows.push_back({delta, pr.f_normal, approach});
      // E7 (docs/physics.md): work of the adhesive force over the separation S = -delta from contact to
      // rupture: trapezoidal rule on the fine internal steps; the step in which the bridge
      // ruptures contributes up to S_c only.
      if (!approach) {
        const double s = std::max(0.0, -delta);
        if (have_prev && prev_fa > 0.0) {
          if (pr.f_adhesive > 0.0) work += 0.5 * (prev_fa + pr.f_adhesive) * (s - prev_s);
          else work += prev_fa * std::max(0.0, std::min(sc, s) - prev_s);
        }
        prev_s = s;
        prev_fa = pr.f_adhesive;
        have_prev = true;
      }
    }
  }
  res.adhesive_energy = work;
  return res;
}

}  // namespace ws::dem
