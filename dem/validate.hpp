// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Input checks before a run starts: a clear InputError and no run (validate once, throw, exit only in main).
#include <string>

#include "dem/particles.hpp"

namespace ws::dem {

/// The start overlaps a run accepts, as a fraction of the smaller diameter of the pair. The
/// full cell of the reference study (contact.k = 120 N/m, a 40 mm bed) settles under its own
/// weight with force-chain overlaps up to 5.1 % (measured on three packings, issue 16), so the
/// limit leaves room for that and still refuses a corrupt or mis-scaled packing (25 % and up).
inline constexpr double kMaxStartOverlap = 0.10;

/// Radii > 0 and finite, masses and moments of inertia of free particles > 0 and finite,
/// finite positions and velocities, and no pair overlapping by more
/// than max_overlap (a fraction of the smaller diameter) at the start.
void validate_particles(const Particles& p, double max_overlap = kMaxStartOverlap);

/// Refuse a time step above the stability limit (docs/physics.md §5.5) with the numbers in the message.
void check_time_step(double dt, double limit, const std::string& key = "time.dt_over_tcol", double t_col = 0.0);

}  // namespace ws::dem
