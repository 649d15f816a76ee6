// SPDX-License-Identifier: GPL-3.0-or-later
#include "dem/validate.hpp"

#include <fmt/format.h>

#include <cmath>
#include <vector>

#include "common/error.hpp"
#include "dem/neighbours.hpp"

namespace ws::dem {

void validate_particles(const Particles& p, double max_overlap) {
  std::vector<std::string> errors;
  auto finite = [](const Vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
  for (std::size_t i = 0; i < p.size() && errors.size() < 20; ++i) {
    if (!(p.radius[i] > 0.0) || !std::isfinite(p.radius[i]))
      errors.push_back(fmt::format("particle {}: radius {} m is not allowed (must be > 0 and finite)", p.id[i], p.radius[i]));
    if (!finite(p.pos[i]))
      errors.push_back(fmt::format("particle {}: position ({}, {}, {}) m is not finite", p.id[i], p.pos[i].x, p.pos[i].y, p.pos[i].z));
    if (p.is_free(i) && (!(p.mass[i] > 0.0) || !std::isfinite(p.mass[i]) || !(p.inertia[i] > 0.0) ||
                         !std::isfinite(p.inertia[i])))
      errors.push_back(fmt::format("particle {}: mass {} kg and moment of inertia {} kg m^2 must be > 0 and finite",
                                   p.id[i], p.mass[i], p.inertia[i]));
    if (!finite(p.vel[i]) || !finite(p.omega[i]))
      errors.push_back(fmt::format("particle {}: velocity or angular velocity is not finite", p.id[i]));
  }
  if (!errors.empty()) throw InputError(errors);
  // Overlaps: a neighbour search with no skin finds every touching pair.
  Particles copy = p;
  NeighbourList nl({0.0, 0.0, false});
  nl.build(copy, Periodicity());
  for (const auto& q : nl.pairs) {
    const double d = norm(copy.pos[q.a] - copy.pos[q.b]);
    const double overlap = copy.radius[q.a] + copy.radius[q.b] - d;
    const double dmin = 2.0 * std::min(copy.radius[q.a], copy.radius[q.b]);
    if (overlap > max_overlap * dmin && (copy.is_free(q.a) || copy.is_free(q.b))) {
      errors.push_back(fmt::format("particles {} and {} overlap by {:.3g} m = {:.3g} of the smaller diameter at the start "
                                   "(allowed up to {:.3g})", copy.id[q.a], copy.id[q.b], overlap, overlap / dmin, max_overlap));
      if (errors.size() >= 20) break;
    }
  }
  if (!errors.empty()) throw InputError(errors);
}

void check_time_step(double dt, double limit, const std::string& key, double t_col) {
  if (!(dt > 0.0) || !std::isfinite(dt))
    throw InputError(fmt::format("{}: time step {} s is not allowed (must be > 0)", key, dt));
  if (dt > limit) {
    std::string msg = fmt::format(
        "{}: time step {:.4g} s is above the stability limit {:.4g} s of the stiffest, lightest pair (docs/physics.md §5.5)", key, dt,
        limit);
    if (t_col > 0) msg += fmt::format("; allowed {} <= {:.4g} (t_col = {:.4g} s)", key, limit / t_col, t_col);
    throw InputError(msg);
  }
}

}  // namespace ws::dem
