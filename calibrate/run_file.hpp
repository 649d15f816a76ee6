// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Reading a DEM run file (docs/run-file.md) into the quantities the calibration
// needs. Missing groups, datasets or attributes and NaN values are InputErrors
// naming the file and the item; an unfinished file is h5::IncompleteFile.
#include <filesystem>
#include <string>
#include <vector>

#include "calibrate/band.hpp"
#include "common/physics/cell.hpp"
#include "common/physics/liquid.hpp"
#include "common/physics/scaling.hpp"

namespace ws::h5 {
class Group;
}

namespace ws::calib {

struct RunParameters {
  std::string model;        ///< contact.model: dry, liquid, linear
  std::string equivalence;  ///< linear.equivalence if recorded ("" otherwise)
  std::string family;       ///< model, or "linear:<equivalence>"
  double vb_nl = 0;         ///< liquid.vb_nl as recorded [nl]
  physics::Liquid liquid;   ///< SI: V_b, gamma (0 for dry), theta
  double kc = 0;            ///< linear.kc [N/m] (may be inf)
  double f_max = 0;         ///< [N]
  double s_c = 0;           ///< rupture / interaction distance for mean particles [m]
  double energy = 0;        ///< adhesive energy E (E7 or E_lin) [J]
  double omega_rot = 0;     ///< [rad/s]
  Scales scales;
  physics::CellGeometry geometry;  ///< as the run file records it; H the nominal fill height
  double H_bed = 0;  ///< the settled bed height the packing measured [m] (parameters/bed_height): E15's H
};

struct RunData {
  std::filesystem::path path;
  RunParameters par;
  GridField gammadot, pressure, shear_stress, omega, solid_fraction;  ///< SI
  /// The shear components the split-bottom flow carries (sigma_rphi, sigma_phiz) [Pa]; empty in
  /// run files that lack them (RunOptions::stress = shear then refuses the file).
  GridField stress_rphi, stress_phiz;
  std::vector<double> t, torque_net, torque_outer, torque_inner;  ///< [s], [N m] (E9)
  double t_start = 0, t_end = 0;      ///< averaging window of the fields [s]
};

RunData read_run(const std::filesystem::path& path);

/// The contact model and its parameters (model, family, V_b, gamma, theta, f_max, S_c, k_c, the
/// adhesive energy of E7) and the scales of §2 from a run file's /parameters, as both scenes
/// write them; InputError naming the file and the item. The cell's items (geometry, H_bed,
/// omega_rot) are read_run's. The shear box has no gravity and records no g: with
/// `g_from_f_g`, g is the one its force unit f_g = rho g (pi/6) d_p^3 was formed with.
RunParameters read_contact_parameters(const std::filesystem::path& path, const h5::Group& par, bool g_from_f_g = false);

}  // namespace ws::calib
