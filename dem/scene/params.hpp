// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Everything a split-bottom scene needs, derived once from the validated configuration
// (SI units inside; docs/physics.md §3-5). Relations between keys (R_i < R_s < R_o, the periodic
// images a wedge needs at R_i within half a turn, the time step below the stability limit)
// are checked here.
#include <cstdint>
#include <string>
#include <variant>

#include "common/config.hpp"
#include "common/physics/scaling.hpp"
#include "dem/contact/pair.hpp"

namespace ws::dem::scene {

struct CellGeometry {
  double R_o = 0, R_i = 0, R_s = 0, H = 0;  ///< [m], scaled
  double Phi = 0;                           ///< wedge angle [rad]
};

struct SceneParams {
  CellGeometry geom;
  double d_p = 0, d_min = 0, d_max = 0, rho = 0;  ///< diameters [m], density [kg/m^3]
  law::NormalLinear normal;
  law::TangentialSpring tangential;
  std::string model;  ///< dry | liquid | linear
  law::LiquidBridge liquid;
  law::LinearAdhesion linear;
  double omega_rot = 0;                 ///< [rad/s]
  double t_col = 0, dt = 0, dt_limit = 0;  ///< [s]
  double skin = 0;                      ///< [m]
  double t_end = 0, ts_interval = 0, snapshot_interval = 0, checkpoint_wall = 0;  ///< [s]
  double ke_threshold = 0, fill_t_max = 0, fill_drag = 0, fill_dt = 0;  ///< fill_dt: settling step [s]
  std::uint64_t seed = 1;
  int threads = 1;
  bool deterministic = true;  ///< run.deterministic
  bool keep_snapshots = false;
  bool snapshot_contacts = false;  ///< output.snapshot_contacts
  std::string cg_kernel;
  double cg_width = 0, cg_spacing = 0, cg_t_start = 0, cg_interval = 0;  ///< [m], [m], [s], [s]

  Scales scales() const { return {d_p, rho, kGravity}; }
  double mass_mean() const;  ///< mass of a sphere of diameter d_p [kg]
  double max_range() const;  ///< largest adhesive range of any pair [m]
  double f_max() const;      ///< adhesive force at contact of two mean particles [N]
  double rupture() const;    ///< rupture distance of two mean particles [m]
};

/// Derive and cross-check; InputError lists every problem with the keys involved.
SceneParams params_from(const config::Config& cfg);

using AnyContact = std::variant<DryContact, LiquidContact, LinearContact>;
/// The one place where the model name picks a law (names are resolved at set-up, never in the time loop).
AnyContact make_contact(const SceneParams& sp);

/// Keys that define a settled packing (geometry, particles, the dry contact, fill, seed).
bool defines_packing(const std::string& key);
/// Keys a resumed run may change: they change neither the physics nor any output (the number
/// of threads: run.deterministic gives the same bits for any; the wall time between
/// checkpoints). Every other key is in the checkpoint's fingerprint (docs/reliability.md).
bool may_change_on_resume(const std::string& key);
/// "key=value" lines of the keys selected by `pick`: fingerprints for packings and checkpoints.
std::string fingerprint(const config::Config& cfg, bool (*pick)(const std::string&));

}  // namespace ws::dem::scene
