// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Particle snapshots and contact networks for ParaView, VTK XML with binary data
// (appended raw, UInt64 block headers): particles as an unstructured grid (.vtu, one vertex
// cell per particle), the contact network as poly data (.vtp, one line per interacting
// pair), and a .pvd index listing both per time (part 0 particles, part 1 contacts).
// Every file carries the writer's provenance in an XML comment. Files are written atomically.
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "dem/particles.hpp"

namespace ws::dem::io {

/// "wetshear VERSION (git DESCRIBE, HASH[, dirty])": who wrote a file.
std::string provenance_text();

/// Particles at time t: points, radius, velocity, angular_velocity, force, id, group
/// (0 free, else the wall group), coordination and bridges per particle.
void write_vtu(const std::filesystem::path& path, const Particles& p, const std::vector<std::uint16_t>& coordination,
               const std::vector<std::uint16_t>& bridges, double t);

/// One line of the contact network: from particle a to its partner b (b's position as seen
/// from a, i.e. its periodic image across the seam where the pair crosses it).
struct ContactLine {
  Vec3 a, b;                    ///< end points [m]
  double f_normal = 0;          ///< net normal force, positive repulsive [N]
  double f_tangential = 0;      ///< magnitude of the tangential force [N]
  double overlap = 0;           ///< delta [m], negative for a stretched bridge
  std::uint32_t id_a = 0, id_b = 0;  ///< persistent particle ids
  std::uint8_t touching = 0, bridge = 0;
};
void write_contacts_vtp(const std::filesystem::path& path, std::span<const ContactLine> lines, double t);

/// A structured grid (.vts) of nx * ny * nz points, x varying fastest, with scalar point
/// data (each array nx * ny * nz values in the same order).
struct NamedArray {
  std::string name;
  std::vector<double> values;
};
void write_vts(const std::filesystem::path& path, std::size_t nx, std::size_t ny, std::size_t nz,
               const std::vector<Vec3>& points, const std::vector<NamedArray>& point_data);

/// One data set of the .pvd time series; `part` 0 for particles, 1 for contacts.
struct PvdEntry {
  double t = 0;
  std::string file;  ///< relative to the .pvd
  int part = 0;
};
/// Rewrite the .pvd index.
void write_pvd(const std::filesystem::path& path, const std::vector<PvdEntry>& entries);

}  // namespace ws::dem::io
