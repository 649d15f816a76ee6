// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Filling the split-bottom cell (docs/physics.md §4.1, §4.3 step 1): rough walls of fixed particles,
// seeded random insertion without overlap, settling under gravity, trimming to H.
#include <filesystem>
#include <functional>

#include "common/config.hpp"
#include "common/h5.hpp"
#include "dem/particles.hpp"
#include "dem/scene/params.hpp"

namespace ws::dem::scene {

struct Packing {
  Particles particles;
  double bed_height = 0;      ///< mean top of the highest particle per column [m]
  double solid_fraction = 0;  ///< in the bulk, away from walls and surface [1]
  double settle_time = 0;     ///< simulated settling time [s]
  bool hit_cap = false;       ///< settling stopped at fill.t_max, not by the kinetic-energy criterion
  std::size_t n_free = 0, n_wall = 0;
};

/// Progress callback: (stage text, simulated settling time so far [s]); fill.t_max caps it.
using ProgressFn = std::function<void(const std::string&, double)>;

/// Rough walls and bottom by random sequential addition of fixed particles (bulk size
/// distribution) on the cylinder shells and the bottom; static inside R_s, rotating outside.
Particles build_walls(const SceneParams& sp, std::uint64_t seed);

/// fill.walls = "shells": about how many wall particles the shells hold (a layer one mean
/// diameter thick at solid fraction 0.6 on the cylinders up to H + 2 d_max and on the bottom).
std::size_t shell_wall_estimate(const SceneParams& sp);

/// Free particles the fill inserts before settling (10 % more than the settled bed keeps).
std::size_t insert_count(const SceneParams& sp);

/// Walls, insertion, settling, trimming to H, settling again.
Packing make_packing(const SceneParams& sp, const ProgressFn& progress = {});

double bed_height(const Particles& p, const SceneParams& sp);
double bulk_solid_fraction(const Particles& p, const SceneParams& sp);

/// The packing's summary (bed height, solid fraction, settling, counts) as attributes.
void write_packing_info(h5::Group& g, const Packing& pk);
void read_packing_info(const h5::Group& g, Packing& pk);

/// cpu_s, wall_s: the fill's cost (process CPU seconds, all threads; wall seconds), stored as
/// cpu_time and wall_time when given.
void save_packing(const std::filesystem::path& path, const Packing& pk, const config::Config& cfg,
                  double cpu_s = -1.0, double wall_s = -1.0);
/// Load a packing; InputError if it was made with different packing-defining keys.
Packing load_packing(const std::filesystem::path& path, const config::Config& cfg);

}  // namespace ws::dem::scene
