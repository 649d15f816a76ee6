// SPDX-License-Identifier: GPL-3.0-or-later
#include "dem/two_particle.hpp"

#include <fmt/format.h>

#include <cmath>
#include <type_traits>
#include <variant>

#include "common/error.hpp"
#include "common/physics/liquid.hpp"
#include "dem/contact/pair.hpp"
#include "dem/scene/params.hpp"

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
  // The options that stand for scene keys (the model, diameter, k, gamma0, the liquid, kc,
  // fmax) are checked against the scene schema by `wetshear-dem contact` (dem/main.cpp); these
  // three belong to this scene alone.
  std::vector<std::string> errors;
  auto check = [&](bool ok, const std::string& msg) {
    if (!ok) errors.push_back(msg);
  };
  check(std::isfinite(o.speed) && o.speed > 0, fmt::format("--speed {}: must be > 0 m/s", o.speed));
  check(o.rows_per_phase >= 200, fmt::format("rows per phase {}: at least 200", o.rows_per_phase));
  check(o.substeps_per_phase >= o.rows_per_phase, "substeps per phase must be >= rows per phase");
  if (!errors.empty()) throw InputError(errors);

  const auto liquid = physics::Liquid::from_keys(o.vb_nl, o.gamma, o.theta_deg);
  const law::NormalLinear normal{o.k, o.gamma0};
  const law::TangentialSpring tang{o.k, o.gamma0, 0.0};
  const double f_liquid = law::bridge_max_force(o.diameter, liquid.gamma, liquid.theta);  // E3
  const double fmax = o.fmax >= 0 ? o.fmax : f_liquid;
  return std::visit(
      [&](const auto& contact) {
        using Adhesion = typename std::decay_t<decltype(contact)>::AdhesionLaw;
        // The adhesive force at contact: E3 for the bridge, the linear law's f_max, none when dry.
        const double f0 = std::is_same_v<Adhesion, law::LiquidBridge> ? f_liquid : Adhesion::kActive ? fmax : 0.0;
        return drive(contact, o, f0);
      },
      scene::make_contact(o.model, normal, tang, liquid, {fmax, o.kc, o.diameter}));
}

}  // namespace ws::dem
