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

void check_two_particle_options(const TwoParticleOptions& o) {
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
}

TwoParticleResult run_two_particle(const TwoParticleOptions& o) {
  check_two_particle_options(o);
  const auto liquid = physics::Liquid::from_keys(o.vb_nl, o.gamma, o.theta_deg);
  const law::NormalLinear normal{o.k, o.gamma0};
  const law::TangentialSpring tang{o.k, o.gamma0, 0.0};
  const double f_liquid = law::bridge_max_force(o.diameter, liquid.gamma, liquid.theta);  // E3
  const double fmax = o.fmax >= 0 ? o.fmax : f_liquid;
  return std::visit(
      [&](const auto& contact) {
        using Adhesion = typename std::decay_t<decltype(contact)>::AdhesionLaw;
        // The adhesive force at contact: E3 for the bridge (as printed), else the law's (none when dry).
        const double f0 = std::is_same_v<Adhesion, law::LiquidBridge> ? f_liquid : contact.contact_force(0.5 * o.diameter);
        return run_two_particle(contact, o, f0);
      },
      scene::make_contact(o.model, normal, tang, liquid, {fmax, o.kc, o.diameter}));
}

}  // namespace ws::dem
