// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// DEM throughput benchmark (issue 8): a settled split-bottom packing sheared for N steps
// after a warm-up; rates of particle steps and contact (pair) updates.
#include <cstdint>
#include <filesystem>
#include <optional>

#include "common/config.hpp"
#include "dem/contact/dispatch.hpp"
#include "dem/particles.hpp"

namespace ws::dem {

/// Kinetic energy (translation and rotation of the free particles) and the mean overlap of
/// the touching pairs at one step: the peer benchmark's agreement check.
struct BedState {
  double kinetic_energy = 0;  ///< [J]
  double mean_overlap = 0;    ///< [m]
  double contacts = 0;        ///< touching pairs
};

struct BenchResult {
  std::size_t particles = 0, free_particles = 0;
  double pairs = 0;                ///< mean pairs in the Verlet list
  double contacts = 0;             ///< mean touching pairs
  double seam_pairs = 0;           ///< mean pairs across the seam (b an image of another angle)
  double seconds = 0;              ///< wall time of the timed steps
  double rebuild_seconds = 0;      ///< of which in neighbour rebuilds
  std::uint64_t steps = 0, rebuilds = 0;
  simd::Level kernel = simd::Level::Scalar;  ///< the pair loop that ran
  BedState start, end;             ///< before and after the timed steps
  double particle_steps_per_s() const { return seconds > 0 ? static_cast<double>(particles) * steps / seconds : 0.0; }
  double contact_updates_per_s() const { return seconds > 0 ? pairs * steps / seconds : 0.0; }
  double pairs_per_particle() const { return pairs / static_cast<double>(particles); }
  double rebuilds_per_1000_steps() const {
    return steps > 0 ? 1000.0 * static_cast<double>(rebuilds) / static_cast<double>(steps) : 0.0;
  }
};

/// cfg: the scene; packing: a settled packing of it (made by fill when absent). With
/// replicate = K > 1 the periodic wedge is copied K times around the axis: a K times wider
/// wedge (K Phi <= 360 deg) with K times the particles, for scaling studies without refilling.
/// simd: the pair loop (EngineSettings::simd; Auto: WETSHEAR_SIMD, else the widest vector level).
BenchResult run_bench(const config::Config& cfg, const std::optional<std::filesystem::path>& packing,
                      std::uint64_t steps, std::uint64_t warmup, int threads, int replicate = 1,
                      simd::Level simd = simd::Level::Auto);

namespace io {
struct LammpsData;
}

/// The peer benchmark's bed (docs/performance.md): the grains of a LAMMPS write_data file
/// (free, at rest or with the file's velocities) under gravity in a cylinder on a floor,
/// with the scene's contact law and time step, no rotation; `steps` timed steps and no
/// warm-up (both programs integrate the same steps from the same state). steps = 0: the
/// file's state only (start == end).
BenchResult run_bed_bench(const config::Config& cfg, const std::filesystem::path& data, std::uint64_t steps, int threads,
                          simd::Level simd = simd::Level::Auto);

/// The container of a bed file: the smooth cylinder inscribed in the box's x-y square
/// (centred on the z axis, which the box must be) and the floor at zlo. Throws InputError
/// for another box.
struct BedContainer {
  double radius = 0, z_floor = 0;  ///< [m]
};
BedContainer bed_container(const io::LammpsData& d, const std::filesystem::path& data);

/// K rotated copies of a periodic wedge packing of angle phi (ids renumbered).
Particles replicate_wedge(const Particles& p, double phi, int k);

}  // namespace ws::dem
