// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Snapshot storage for recomputing the coarse-grained fields after a run with another
// kernel, width or window (docs/physics.md §6; docs/coarse-graining.md §7, docs/run-file.md).
//
// Layout: /snapshots/NNNNNN (6-digit index, in time order), each group with attribute
// `time` (s) and datasets pos, vel (n x 3; m, m/s), mass (kg), radius (m), is_free,
// bridges (n; bridges may have length 0), contact_ij (m x 2), contact_xi, contact_xj,
// contact_point (m x 3; m), contact_force (m x 3; N), contact_touching (m).
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "common/h5.hpp"
#include "dem/cg/accumulator.hpp"

namespace ws::dem::cg {

/// A snapshot read back from a file: owns its arrays; view() gives the Accumulator's input.
struct Snapshot {
  double time = 0;
  std::vector<Vec3> pos, vel;
  std::vector<double> mass, radius;
  std::vector<std::uint8_t> is_free;
  std::vector<std::uint16_t> bridges;
  std::vector<ContactView> contacts;
  ParticleView view() const { return {pos, vel, mass, radius, is_free, bridges}; }
};

/// "000042" for index 42: the name of a snapshot group under /snapshots.
std::string snapshot_name(std::size_t index);
/// Write one snapshot into `group` (e.g. root.create_group("snapshots").create_group(snapshot_name(k))).
void write_snapshot(h5::Group& group, const ParticleView& particles, std::span<const ContactView> contacts, double time);
Snapshot read_snapshot(const h5::Group& group);
/// Names of the child groups of `snapshots`, sorted (= time order for snapshot_name()).
std::vector<std::string> snapshot_names(const h5::Group& snapshots);

/// Read the snapshots of the complete run file `run_file` whose time lies in [t0, t1],
/// coarse-grain them with `options` (its window is replaced by [t0, t1]; a wedge_angle <= 0
/// means the run's /parameters attribute Phi) on `grid` (default: the grid of the run's
/// /fields), and write `out_file` atomically (h5::Writer) with /fields, a copy of the run's
/// root and /parameters attributes, and the root attribute `recomputed_from`.
/// Throws InputError if the run kept no snapshots or none lies in the window.
void recompute(const std::filesystem::path& run_file, Options options, double t0, double t1,
               const std::filesystem::path& out_file, std::optional<Grid> grid = std::nullopt);

}  // namespace ws::dem::cg
