// SPDX-License-Identifier: GPL-3.0-or-later
#include "dem/two_particle.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "common/error.hpp"
#include "common/physics/scaling.hpp"
#include "dem/contact/pair.hpp"

namespace ws::dem {
namespace {

template <class Law>
TwoParticleResult drive(const Law& law, const TwoParticleOptions& o, double f_max) {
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

}  // namespace

TwoParticleResult run_two_particle(const TwoParticleOptions& o) {
  std::vector<std::string> errors;
  auto check = [&](bool ok, const std::string& msg) {
    if (!ok) errors.push_back(msg);
  };
  check(o.model == "dry" || o.model == "liquid" || o.model == "linear",
        fmt::format("--model {}: expected dry, liquid or linear", o.model));
  check(std::isfinite(o.diameter) && o.diameter > 0, fmt::format("--diameter {}: must be > 0 m", o.diameter));
  check(std::isfinite(o.vb_nl) && o.vb_nl >= 0, fmt::format("--vb-nl {}: must be >= 0 nl", o.vb_nl));
  check(std::isfinite(o.gamma) && o.gamma >= 0, fmt::format("--gamma {}: must be >= 0 N/m", o.gamma));
  check(o.theta_deg >= 0 && o.theta_deg < 90, fmt::format("--theta-deg {}: allowed [0, 90)", o.theta_deg));
  check(o.kc > 0, fmt::format("--kc {}: must be > 0 N/m (inf allowed)", o.kc));
  check(std::isfinite(o.speed) && o.speed > 0, fmt::format("--speed {}: must be > 0 m/s", o.speed));
  check(o.rows_per_phase >= 200, fmt::format("rows per phase {}: at least 200", o.rows_per_phase));
  check(o.k > 0 && std::isfinite(o.k), fmt::format("--k {}: must be > 0 N/m", o.k));
  check(std::isfinite(o.gamma0) && o.gamma0 >= 0, fmt::format("--gamma0 {}: must be >= 0 kg/s", o.gamma0));
  check(o.fmax == -1.0 || (std::isfinite(o.fmax) && o.fmax >= 0),
        fmt::format("--fmax {}: must be >= 0 N (default: the liquid f_max)", o.fmax));
  check(o.substeps_per_phase >= o.rows_per_phase, "substeps per phase must be >= rows per phase");
  if (!errors.empty()) throw InputError(errors);

  const double theta = o.theta_deg * std::numbers::pi / 180.0;
  law::NormalLinear normal{o.k, o.gamma0};
  law::TangentialSpring tang{o.k, o.gamma0, 0.0};
  const double f_liquid = law::bridge_max_force(o.diameter, o.gamma, theta);  // E3
  if (o.model == "dry") return drive(DryContact{normal, tang, {}}, o, 0.0);
  if (o.model == "liquid")
    return drive(LiquidContact{normal, tang, {o.gamma, theta, o.vb_nl * kNanolitre}}, o, f_liquid);
  const double fmax = o.fmax >= 0 ? o.fmax : f_liquid;
  return drive(LinearContact{normal, tang, {fmax, o.kc, o.diameter}}, o, fmax);
}

}  // namespace ws::dem
