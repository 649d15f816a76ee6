#pragma once
// DEM throughput benchmark (issue 8): a settled split-bottom packing sheared for N steps
// after a warm-up; rates of particle steps and contact (pair) updates.
#include <cstdint>
#include <filesystem>
#include <optional>

#include "common/config.hpp"
#include "dem/particles.hpp"

namespace ws::dem {

struct BenchResult {
  std::size_t particles = 0, free_particles = 0;
  double pairs = 0;                ///< mean pairs in the Verlet list
  double contacts = 0;             ///< mean touching pairs
  double seam_pairs = 0;           ///< mean pairs across the seam (b an image of another angle)
  double seconds = 0;              ///< wall time of the timed steps
  double rebuild_seconds = 0;      ///< of which in neighbour rebuilds
  std::uint64_t steps = 0, rebuilds = 0;
  double particle_steps_per_s() const { return static_cast<double>(particles) * steps / seconds; }
  double contact_updates_per_s() const { return pairs * steps / seconds; }
  double pairs_per_particle() const { return pairs / static_cast<double>(particles); }
  double rebuilds_per_1000_steps() const { return 1000.0 * static_cast<double>(rebuilds) / static_cast<double>(steps); }
};

/// cfg: the scene; packing: a settled packing of it (made by fill when absent). With
/// replicate = K > 1 the periodic wedge is copied K times around the axis: a K times wider
/// wedge (K Phi <= 360 deg) with K times the particles, for scaling studies without refilling.
BenchResult run_bench(const config::Config& cfg, const std::optional<std::filesystem::path>& packing,
                      std::uint64_t steps, std::uint64_t warmup, int threads, int replicate = 1);

/// K rotated copies of a periodic wedge packing of angle phi (ids renumbered).
Particles replicate_wedge(const Particles& p, double phi, int k);

}  // namespace ws::dem
