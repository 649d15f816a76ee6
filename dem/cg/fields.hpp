// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Time-averaged coarse-grained fields on the regular (r, z) grid (docs/physics.md §6) and their
// HDF5 form, the run file's /fields group (docs/run-file.md, docs/coarse-graining.md).
#include <cstddef>
#include <string>
#include <vector>

#include "common/h5.hpp"

namespace ws::dem::cg {

/// Regular grid of nodes r = r_min + a * spacing (a = 0 .. nr-1, the last node <= r_max),
/// likewise in z. All in m. r_min must be > 0 (the toroidal average divides by r).
struct Grid {
  double r_min = 0, r_max = 0, z_min = 0, z_max = 0, spacing = 0;
  std::size_t nr() const;
  std::size_t nz() const;
  double r(std::size_t a) const { return r_min + static_cast<double>(a) * spacing; }
  double z(std::size_t b) const { return z_min + static_cast<double>(b) * spacing; }
  void validate() const;  ///< throws InputError
};

/// Every 2-D field has nr * nz values, row-major, index [a * nz + b] for node (r_a, z_b).
/// Fields describe the free (bulk) particles only; wall particles enter through the
/// contact stress of their contacts with free particles. Where no free particle's kernel
/// reaches a node (mass sum below 1e-9 of its grid maximum), velocities, strain rates and
/// per-particle counts are 0.
struct Fields {
  std::size_t nr = 0, nz = 0;
  std::vector<double> r, z;  ///< node coordinates [m]

  std::vector<double> density, solid_fraction;            // kg/m^3, 1
  std::vector<double> momentum_r, momentum_phi, momentum_z;  // kg/(m^2 s) = density * velocity
  std::vector<double> v_r, v_phi, v_z, omega;             // m/s, rad/s
  // Total stress = kinetic + contact, cylindrical components, compression positive [Pa]
  // (symmetric part of the contact tensor).
  std::vector<double> stress_rr, stress_rphi, stress_rz, stress_phiphi, stress_phiz, stress_zz;
  std::vector<double> kinetic_stress_rr, kinetic_stress_rphi, kinetic_stress_rz, kinetic_stress_phiphi,
      kinetic_stress_phiz, kinetic_stress_zz;
  std::vector<double> P, tau;  // Pa
  std::vector<double> strain_rate_rr, strain_rate_rphi, strain_rate_rz, strain_rate_phiphi, strain_rate_phiz,
      strain_rate_zz;           // 1/s
  std::vector<double> gammadot;  // 1/s
  std::vector<double> coordination, bridges_per_particle;  // 1

  // Averaging record (attributes of /fields).
  long long n_snapshots = 0;
  double t_start = 0, t_end = 0;  ///< averaging window [s]
  std::string kernel;
  double width = 0, wedge_angle = 0;  // m, rad

  std::size_t index(std::size_t a, std::size_t b) const { return a * nz + b; }
};

/// Name, unit and meaning of each 2-D field: the one table behind write_fields,
/// read_fields and the documentation (docs/run-file.md /fields).
struct FieldInfo {
  const char* name;
  const char* unit;
  std::vector<double> Fields::*member;
  const char* description;
};
const std::vector<FieldInfo>& field_table();

/// Write the fields into `group` (normally the run file's /fields): datasets r, z and
/// every entry of field_table() with dims {nr, nz} and its unit; attributes t_start,
/// t_end (s), n_snapshots, kernel, width (m), wedge_angle (rad).
void write_fields(h5::Group& group, const Fields& f);
/// Read back what write_fields wrote.
Fields read_fields(const h5::Group& group);

}  // namespace ws::dem::cg
