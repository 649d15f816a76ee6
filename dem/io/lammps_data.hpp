// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Reader for the text files LAMMPS's write_data produces with atom_style sphere: the
// header (atom count, box bounds) and the sections "Atoms # sphere" (id type diameter
// density x y z [ix iy iz]) and "Velocities" (id vx vy vz wx wy wz). Other sections
// (Masses, Pair Coeffs, ...) are skipped. Used by the peer benchmark (docs/performance.md),
// whose bed LAMMPS settles and both programs then integrate. Units as the file's (SI here).
#include <cstdint>
#include <filesystem>
#include <vector>

#include "dem/particles.hpp"
#include "dem/vec3.hpp"

namespace ws::dem::io {

struct LammpsData {
  Vec3 lo, hi;  ///< box bounds (xlo xhi, ylo yhi, zlo zhi)
  struct Atom {
    std::uint64_t id = 0;
    double diameter = 0, density = 0;
    Vec3 x, v, omega;
  };
  std::vector<Atom> atoms;  ///< in increasing id order
};

/// Parse a write_data file. Throws InputError naming the file, line and value on anything
/// it cannot read: a missing atom count or Atoms section, a style other than sphere, a
/// malformed line, a non-positive diameter or density, duplicate or unknown ids.
LammpsData read_lammps_data(const std::filesystem::path& file);

/// The atoms as free particles (solid spheres of the file's diameter and density, with its
/// velocities and spins), in increasing id order, ids renumbered from 0.
Particles particles_from(const LammpsData& d);

}  // namespace ws::dem::io
