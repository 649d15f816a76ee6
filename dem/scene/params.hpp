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
#include "common/physics/cell.hpp"
#include "common/physics/liquid.hpp"
#include "common/physics/scaling.hpp"
#include "dem/contact/pair.hpp"

namespace ws::dem {
struct EngineSettings;  // dem/engine.hpp
}  // namespace ws::dem

namespace ws::dem::scene {

using physics::CellGeometry;  ///< [m], scaled by geometry.scale; Phi the wedge [rad]

using AnyContact = std::variant<DryContact, LiquidContact, LinearContact>;
/// The one place where the model name (contact.model: dry, liquid or linear; InputError for
/// another) picks a law. Names are resolved at set-up, never in the time loop; everything
/// after dispatches on the variant with std::visit.
AnyContact make_contact(const std::string& model, const law::NormalLinear& normal,
                        const law::TangentialSpring& tangential, const physics::Liquid& liquid,
                        const law::LinearAdhesion& linear, double bridge_radius_scale = 1.0);

struct SceneParams {
  CellGeometry geom;
  double d_p = 0, d_min = 0, d_max = 0, rho = 0;  ///< diameters [m], density [kg/m^3]
  AnyContact contact;  ///< the law contact.model chose, with its parameters
  double omega_rot = 0;                 ///< [rad/s]
  double t_col = 0, dt = 0, dt_limit = 0;  ///< [s]
  double skin = 0;                      ///< [m]
  double t_end = 0, ts_interval = 0, snapshot_interval = 0, checkpoint_wall = 0;  ///< [s]
  double ke_threshold = 0, fill_t_max = 0, fill_drag = 0, fill_dt = 0;  ///< fill_dt: settling step [s]
  std::string fill_walls = "rsa";  ///< fill.walls: "rsa" (random sequential addition) or "shells" (cut from a bed)
  std::uint64_t seed = 1;
  int threads = 1;
  bool deterministic = true;  ///< run.deterministic
  bool keep_snapshots = false;
  bool snapshot_contacts = false;  ///< output.snapshot_contacts
  std::string cg_kernel;
  double cg_width = 0, cg_spacing = 0, cg_t_start = 0, cg_interval = 0;  ///< [m], [m], [s], [s]

  Scales scales() const { return {d_p, rho, kGravity}; }
  const law::NormalLinear& normal() const;          ///< of the chosen law (every law has the same)
  const law::TangentialSpring& tangential() const;  ///< of the chosen law
  double mass_mean() const;  ///< mass of a sphere of diameter d_p [kg]
  /// Mean particle volume [m^3]: pi/6 <d^3> of the uniform diameter distribution on [d_min, d_max].
  double mean_volume() const;
  double max_range() const;  ///< largest adhesive range of any pair [m]
  double f_max() const;      ///< adhesive force at contact of two mean particles [N]
  double rupture() const;    ///< rupture distance of two mean particles [m]
};

/// Derive and cross-check; InputError lists every problem with the keys involved.
SceneParams params_from(const config::Config& cfg);

/// The warning for OpenMP threads that will share their cores with other processes, or "": more
/// than one thread, a wait policy other than passive (OMP_WAIT_POLICY's text, "" when unset: the
/// default spins at each barrier), and other processes keeping busy (`busy`, in cores) more than
/// the cores leave free beside the threads. docs/performance.md measured 8.8x the wall time of
/// OMP_WAIT_POLICY=passive for two spinning threads beside a sweep on two cores.
std::string shared_cores_warning(int threads, int cores, double busy, const std::string& wait_policy);
/// run.threads applied (0: OpenMP's own count, all cores unless OMP_NUM_THREADS says otherwise), with
/// shared_cores_warning on stderr.
void use_threads(int threads);

/// What the engine runs with: the shear of the cell (time.dt_over_tcol, the rotation,
/// run.deterministic), the settling of the fill (fill.dt_over_tcol, the fill's drag, nothing
/// turning, always the deterministic sum: run.deterministic does not define a packing), or the
/// shear box (time.dt_over_tcol, run.deterministic; no gravity, nothing turning, no re-sort:
/// its boundary moves the particles, E54).
enum class Stage { Shear, Settle, Box };
EngineSettings engine_settings(const SceneParams& sp, Stage stage);

/// Keys that define a settled packing (geometry, particles, the dry contact, fill, seed).
bool defines_packing(const std::string& key);
/// Keys a resumed run may change: they change neither the physics nor any output (the number
/// of threads: run.deterministic gives the same bits for any; the wall time between
/// checkpoints). Every other key is in the checkpoint's fingerprint (docs/reliability.md).
bool may_change_on_resume(const std::string& key);
/// A key added after packings and run files were written, at the value those files were made
/// with (fill.walls = "rsa", liquid.radius = "effective"): left out of fingerprints, run files' keys and `plan --keys`, so
/// that the earlier packings, checkpoints and runs stay valid and shareable.
bool unrecorded_default(const config::Config& cfg, const std::string& key);
/// The same for a key's text as a fingerprint holds it: a fingerprint that records it at this value
/// (written while it was recorded) and one that does not are the same run.
bool unrecorded_value(const std::string& key, const std::string& text);
/// "key=value" lines of the keys selected by `pick` (not the unrecorded defaults): fingerprints
/// for packings and checkpoints.
std::string fingerprint(const config::Config& cfg, bool (*pick)(const std::string&));
/// The keys whose values differ between two fingerprints, with both values ("output.ts_interval
/// (0.1 in the checkpoint, 0.05 now), ..."); empty if equal. A key one side lacks is no difference
/// where the other holds it at its unrecorded value (unrecorded_value).
std::string fingerprint_difference(const std::string& then, const std::string& now);

}  // namespace ws::dem::scene
