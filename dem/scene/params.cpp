// SPDX-License-Identifier: GPL-3.0-or-later
#include "dem/scene/params.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "common/error.hpp"
#include "common/physics/scaling.hpp"
#include "dem/engine.hpp"
#include "dem/periodicity.hpp"
#include "dem/validate.hpp"
#include "common/physics/timestep.hpp"
#include "common/scene_schema.hpp"

namespace ws::dem::scene {
namespace {
constexpr double kDeg = kDegree;
constexpr double kMaxSteps = 1e12;       ///< steps of a run or a settling (the counter is exact far beyond)
constexpr double kMaxRows = 1e7;         ///< time-series rows or output files of one run
constexpr double kMaxParticles = 5e7;    ///< particles of a cell, nodes of a field grid
constexpr std::size_t kMaxNameLength = 1024;

/// Problems of a periodic wedge (docs/physics.md §4.1), or "": at most 180 deg, the images needed at
/// the inner wall (no particle centre is nearer the axis than R_i) within m Phi < pi, and
/// room for the largest particle clear of its own copies inside R_o.
std::string wedge_problem(const CellGeometry& g, double reach, double d_max) {
  const Periodicity per(g.Phi);
  if (!per.periodic()) return "";
  const double deg = g.Phi / kDeg;
  if (g.Phi > std::numbers::pi)
    return fmt::format("geometry.phi_deg = {:.4g}: a periodic wedge (here with R_i = {:.4g} m) must be narrower "
                       "than 180 deg; allowed: phi_deg < 180, or the full ring (360)", deg, g.R_i);
  const double r_big = 0.5 * d_max;
  if (per.clear_of_own_images(r_big) >= g.R_o - r_big)
    return fmt::format("geometry.phi_deg = {:.4g}: the wedge is narrower than the largest particle (d_max = {:.4g} m) "
                       "everywhere inside R_o = {:.4g} m, so it would overlap its own periodic copies; allowed: "
                       "phi_deg > {:.4g}, or the full ring (360)",
                       deg, d_max, g.R_o, 2.0 * std::asin(r_big / (g.R_o - r_big)) / kDeg);
  const int m = per.images_needed(g.R_i, reach);
  if (m <= per.max_images()) return "";
  std::string allowed;
  if (reach >= 2.0 * g.R_i) {
    allowed = fmt::format("no periodic wedge at this R_i (the reach exceeds 2 R_i); use the full ring (360) or "
                          "R_i > {:.4g} m", 0.5 * reach);
  } else {
    const double span = 2.0 * std::asin(reach / (2.0 * g.R_i)) / kDeg;  // the angle images 1..m must cover
    allowed = fmt::format("wedges with ceil({0:.4g} / phi_deg) * phi_deg < 180 and at most {1} images, e.g. "
                          "{2:.4g} <= phi_deg <= {3:.4g} or {0:.4g} <= phi_deg < 180; a larger R_i; or the full "
                          "ring (360)", span, Periodicity::kMaxImage, span / Periodicity::kMaxImage, 180.0 - span);
  }
  return fmt::format("geometry.phi_deg = {:.4g}: at R_i = {:.4g} m this wedge needs periodic images up to +-{} to "
                     "cover the interaction reach {:.4g} m (d_max + rupture distance + skin), but images are valid "
                     "only while m * phi_deg < 180 (here m <= {}); allowed: {}",
                     deg, g.R_i, m, reach, per.max_images(), allowed);
}
}  // namespace

double SceneParams::mass_mean() const { return rho * std::numbers::pi / 6.0 * d_p * d_p * d_p; }

double SceneParams::mean_volume() const {
  const double a = d_min, b = d_max;  // <d^3> of the uniform distribution on [a, b]
  const double cube = b > a ? (b * b * b * b - a * a * a * a) / (4.0 * (b - a)) : a * a * a;
  return std::numbers::pi / 6.0 * cube;
}

const law::NormalLinear& SceneParams::normal() const {
  return std::visit([](const auto& law) -> const law::NormalLinear& { return law.normal; }, contact);
}

const law::TangentialSpring& SceneParams::tangential() const {
  return std::visit([](const auto& law) -> const law::TangentialSpring& { return law.tangential; }, contact);
}

double SceneParams::max_range() const {
  const double r = 0.5 * d_max;  // the largest effective radius
  return std::visit([&](const auto& law) { return law.range(r); }, contact);
}

double SceneParams::f_max() const {
  return std::visit([&](const auto& law) { return law.contact_force(0.5 * d_p); }, contact);
}

double SceneParams::rupture() const {
  return std::visit([&](const auto& law) { return law.range(0.5 * d_p); }, contact);
}

namespace {

/// The keys read into SI parameters, the law built; nothing derived from the time step yet.
SceneParams read_keys(const config::Config& c) {
  SceneParams s;
  s.geom = scene_geometry(c);
  s.d_p = c.real("particles.d_mean");
  const double ratio = c.real("particles.size_ratio");
  s.d_min = 2.0 * s.d_p / (1.0 + ratio);  // uniform in [d_min, ratio d_min] with mean d_p (§4.2)
  s.d_max = ratio * s.d_min;
  s.rho = c.real("particles.density");
  const law::NormalLinear normal{c.real("contact.k"), c.real("contact.gamma0")};
  const law::TangentialSpring tangential{c.real("contact.kt_over_k") * normal.k,
                                         c.real("contact.gammat_over_gamma0") * normal.gamma0, c.real("contact.mu_p")};
  const auto liquid = physics::Liquid::from_keys(c.real("liquid.vb_nl"), c.real("liquid.gamma"), c.real("liquid.theta_deg"));
  const double fmax = c.is_auto("linear.fmax") ? law::bridge_max_force(s.d_p, liquid.gamma, liquid.theta)  // E3
                                               : c.real("linear.fmax");
  s.contact = make_contact(c.str("contact.model"), normal, tangential, liquid,
                           {fmax, c.real("linear.kc"), s.d_p, c.boolean("linear.size_scaled")},
                           c.str("liquid.radius") == "reduced" ? 0.5 : 1.0);  // E59 (E5r)
  s.omega_rot = 2.0 * std::numbers::pi * c.real("drive.f_rot");
  s.skin = c.real("neighbours.skin") * s.d_p;
  s.t_end = c.real("time.t_end");
  s.ts_interval = c.real("output.ts_interval");
  s.snapshot_interval = c.real("output.snapshot_interval");
  s.checkpoint_wall = c.real("output.checkpoint_interval");
  s.ke_threshold = c.real("fill.ke_threshold");
  s.fill_t_max = c.real("fill.t_max");
  s.fill_drag = c.real("fill.drag");
  s.fill_walls = c.str("fill.walls");
  s.seed = static_cast<std::uint64_t>(c.integer("run.seed"));
  s.threads = static_cast<int>(c.integer("run.threads"));
  s.deterministic = c.boolean("run.deterministic");
  s.keep_snapshots = c.boolean("output.keep_snapshots");
  s.snapshot_contacts = c.boolean("output.snapshot_contacts");
  s.cg_kernel = c.str("cg.kernel");
  s.cg_width = c.real("cg.width") * s.d_p;
  s.cg_spacing = c.real("cg.spacing") * s.d_p;
  s.cg_t_start = c.real("cg.t_start");
  s.cg_interval = c.real("cg.interval");
  return s;
}

/// The cell's relations: radii in order, the gap and the height for the particles, the wedge.
void check_cell(const SceneParams& s, double scale, std::vector<std::string>& errors) {
  const auto& g = s.geom;
  if (!(g.R_i < g.R_s && g.R_s < g.R_o))
    errors.push_back(fmt::format("geometry: need R_i < R_s < R_o, got R_i = {} m, R_s = {} m, R_o = {} m (after scale {})",
                                 g.R_i, g.R_s, g.R_o, scale));
  if (g.R_o - g.R_i < 4.0 * s.d_max)
    errors.push_back(fmt::format("geometry: the gap R_o - R_i = {:.4g} m must hold at least 4 of the largest particles "
                                 "({:.4g} m)", g.R_o - g.R_i, 4.0 * s.d_max));
  if (g.H < 2.0 * s.d_p)
    errors.push_back(fmt::format("geometry.H: fill height {:.4g} m (scaled) must be at least 2 d_p = {:.4g} m", g.H,
                                 2.0 * s.d_p));
  // The neighbour list's largest centre-to-centre cut: 2 r_max + rupture distance + skin.
  if (const std::string w = wedge_problem(g, s.d_max + s.max_range() + s.skin, s.d_max); !w.empty()) errors.push_back(w);
}

/// t_col (E25), the steps of the shear and the settling and the stability limit (E26); throws
/// (with the errors so far) where the masses or the damping leave no collision time.
void derive_time_steps(SceneParams& s, const config::Config& c, std::vector<std::string>& errors) {
  const law::NormalLinear& normal = s.normal();
  s.t_col = physics::collision_time(normal.k, normal.gamma0, 0.5 * s.mass_mean());  // E25, two mean particles
  s.dt = c.real("time.dt_over_tcol") * s.t_col;
  const double m_min = s.rho * std::numbers::pi / 6.0 * s.d_min * s.d_min * s.d_min;
  s.dt_limit = physics::stability_limit(normal.k, s.tangential().kt, normal.gamma0, m_min);
  s.fill_dt = c.real("fill.dt_over_tcol") * s.t_col;
  // The derived quantities, each blamed on the keys it comes from (a NaN must not reach a
  // message about another key).
  if (!(m_min > 0.0) || !std::isfinite(m_min)) {
    errors.push_back(fmt::format("particles.d_mean = {} m, particles.density = {} kg/m^3: the smallest particle's mass "
                                 "{} kg is not a positive number", s.d_p, s.rho, m_min));
    throw InputError(errors);
  }
  if (!std::isfinite(s.t_col)) {
    const double m_r = 0.5 * s.mass_mean(), critical = 2.0 * std::sqrt(normal.k * m_r);
    errors.push_back(fmt::format(
        "contact.gamma0 = {} kg/s with contact.k = {} N/m: the contact of two mean particles (reduced mass {:.4g} kg) "
        "is overdamped, so it has no collision time t_col to set the time step (§5.5); allowed contact.gamma0 < "
        "2 sqrt(k m_r) = {:.4g} kg/s, or a larger contact.k", normal.gamma0, normal.k, m_r, critical));
    throw InputError(errors);
  }
  for (const auto& [key, dt] : {std::pair{"time.dt_over_tcol", s.dt}, std::pair{"fill.dt_over_tcol", s.fill_dt}})
    if (!(dt <= s.dt_limit))
      errors.push_back(fmt::format(
          "{} = {}: the time step {:.4g} s is above the stability limit {:.4g} s of the stiffest, lightest "
          "pair (d_min = {:.4g} m); allowed {} <= {:.4g} (§5.5)",
          key, dt / s.t_col, dt, s.dt_limit, s.d_min, key, s.dt_limit / s.t_col));
  if (const auto* linear = std::get_if<LinearContact>(&s.contact); linear && !(linear->adhesion.fmax > 0))
    errors.push_back("linear.fmax: the linear model needs f_max > 0 (set linear.fmax or liquid.gamma > 0)");
}

/// Counts that must fit the integers and the memory they are kept in; the settling's drag.
void check_counts(const SceneParams& s, const config::Config& c, std::vector<std::string>& errors) {
  const double steps = s.t_end / s.dt, fill_steps = s.fill_t_max / s.fill_dt;
  if (!(steps <= kMaxSteps))
    errors.push_back(fmt::format("time.t_end = {} s with time.dt_over_tcol = {} (dt = {:.4g} s): {:.4g} steps; allowed "
                                 "at most {:.0e} (a longer time or a smaller step does not fit the step counter)",
                                 s.t_end, c.real("time.dt_over_tcol"), s.dt, steps, kMaxSteps));
  if (!(fill_steps <= kMaxSteps))
    errors.push_back(fmt::format("fill.t_max = {} s with fill.dt_over_tcol = {} (dt = {:.4g} s): {:.4g} settling steps; "
                                 "allowed at most {:.0e}", s.fill_t_max, c.real("fill.dt_over_tcol"), s.fill_dt,
                                 fill_steps, kMaxSteps));
  for (const auto& [key, interval] : {std::pair{"output.ts_interval", s.ts_interval},
                                       std::pair{"output.snapshot_interval", s.snapshot_interval},
                                       std::pair{"cg.interval", s.cg_interval}})
    if (interval > 0 && !(s.t_end / std::max(interval, s.dt) <= kMaxRows))
      errors.push_back(fmt::format("{} = {} s: {:.4g} outputs over time.t_end = {} s; allowed at most {:.0e} (each "
                                   "is kept or written)", key, interval, s.t_end / std::max(interval, s.dt), s.t_end,
                                   kMaxRows));
  // The explicit drag term of the settling (v -= drag v dt/2 per half kick) needs drag dt <= 1.
  if (!(s.fill_drag * s.fill_dt <= 1.0))
    errors.push_back(fmt::format("fill.drag = {} 1/s: with the settling step {:.4g} s the explicit drag is unstable; "
                                 "allowed fill.drag <= 1 / dt = {:.4g} 1/s", s.fill_drag, s.fill_dt, 1.0 / s.fill_dt));
  const auto& g = s.geom;
  const double v_mean = std::numbers::pi / 6.0 * s.d_p * s.d_p * s.d_p;
  const double n = 0.66 * 0.5 * g.Phi * (g.R_o * g.R_o - g.R_i * g.R_i) * g.H / v_mean;
  if (!(n <= kMaxParticles))
    errors.push_back(fmt::format("geometry and particles.d_mean = {} m: the cell would hold about {:.3g} particles; "
                                 "allowed at most {:.0e} (memory)", s.d_p, n, kMaxParticles));
  const double nodes = (g.R_o - g.R_i) / s.cg_spacing * (g.H + s.d_p) / s.cg_spacing;
  if (!(nodes <= kMaxParticles))
    errors.push_back(fmt::format("cg.spacing = {} d_p: the field grid would have {:.3g} nodes; allowed at most {:.0e}",
                                 c.real("cg.spacing"), nodes, kMaxParticles));
}

/// The settled bed under its own weight, the scene's name, the averaging window.
void check_bed_and_output(const SceneParams& s, const config::Config& c, std::vector<std::string>& errors) {
  // The bed's own weight compresses the bottom contacts: pressure rho g H on a contact
  // area d_p^2 (the solid fraction ~0.6 lowers it, force chains raise it), overlap F / k. A run refuses start overlaps
  // above kMaxStartOverlap of the smaller diameter (validate_particles), so a fill whose
  // settled bed would exceed it is refused here, before the compute.
  const auto& g = s.geom;
  const double k = s.normal().k;
  const double overlap = s.rho * kGravity * g.H * s.d_p * s.d_p / k;
  if (!(overlap <= kMaxStartOverlap * s.d_min))
    errors.push_back(fmt::format(
        "contact.k = {} N/m with particles.density = {} kg/m^3 and geometry.H = {:.4g} m (scaled): the settled bed "
        "would overlap by about {:.3g} of the smallest diameter under its own weight, more than the {} a run "
        "accepts at its start; allowed contact.k >= {:.4g} N/m (or a lighter or lower bed)",
        k, s.rho, g.H, overlap / s.d_min, kMaxStartOverlap, k * overlap / (kMaxStartOverlap * s.d_min)));
  if (const std::string& name = c.str("scene.name"); name.size() > kMaxNameLength)
    errors.push_back(fmt::format("scene.name = \"{}...\": {} characters; allowed at most {} (stored as an attribute)",
                                 name.substr(0, 20), name.size(), kMaxNameLength));
  if (s.cg_t_start > s.t_end)
    errors.push_back(fmt::format("cg.t_start = {} s is after time.t_end = {} s: no averaging window", s.cg_t_start,
                                 s.t_end));
}

}  // namespace

SceneParams params_from(const config::Config& c) {
  SceneParams s = read_keys(c);
  std::vector<std::string> errors;
  check_cell(s, c.real("geometry.scale"), errors);
  derive_time_steps(s, c, errors);
  check_counts(s, c, errors);
  check_bed_and_output(s, c, errors);
  if (!errors.empty()) throw InputError(errors);
  return s;
}

AnyContact make_contact(const std::string& model, const law::NormalLinear& normal,
                        const law::TangentialSpring& tangential, const physics::Liquid& liquid,
                        const law::LinearAdhesion& linear, double bridge_radius_scale) {
  if (model == "dry") return DryContact{normal, tangential, {}};
  if (model == "liquid") return LiquidContact{normal, tangential, law::LiquidBridge(liquid, bridge_radius_scale)};
  if (model == "linear") return LinearContact{normal, tangential, linear};
  throw InputError(fmt::format("contact model '{}': expected dry, liquid or linear", model));
}

EngineSettings engine_settings(const SceneParams& sp, Stage stage) {
  EngineSettings es;
  es.gravity = {0, 0, -kGravity};
  es.skin = sp.skin;
  if (stage == Stage::Settle) {
    es.dt = sp.fill_dt;  // fill.dt_over_tcol: the packing does not depend on the shear's time step
    es.drag = sp.fill_drag;
    return es;
  }
  es.dt = sp.dt;
  es.deterministic = sp.deterministic;
  if (stage == Stage::Box) {
    es.gravity = {};
    es.sort = false;
  } else {
    es.omega_rot = sp.omega_rot;
  }
  return es;
}

bool defines_packing(const std::string& key) {
  for (const char* prefix : {"geometry.", "particles.", "fill.", "scene."})
    if (key.starts_with(prefix)) return key != "scene.name";
  return key == "contact.k" || key == "contact.gamma0" || key == "contact.kt_over_k" ||
         key == "contact.gammat_over_gamma0" || key == "contact.mu_p" || key == "run.seed" ||
         key == "neighbours.skin";  // the settling step is fill.dt_over_tcol, not the shear's
}

bool may_change_on_resume(const std::string& key) {
  return key == "run.threads" || key == "output.checkpoint_interval";
}

bool unrecorded_value(const std::string& key, const std::string& text) {
  return (key == "fill.walls" && text == "rsa") ||           // twelfth session; the walls built before it
         (key == "liquid.radius" && text == "effective");    // fourteenth; E5 as every run before it
}

bool unrecorded_default(const config::Config& cfg, const std::string& key) {
  return unrecorded_value(key, cfg.text(key));
}

std::string fingerprint(const config::Config& cfg, bool (*pick)(const std::string&)) {
  std::string s;
  for (const auto& [key, value] : cfg.values())
    if (pick(key) && !unrecorded_default(cfg, key)) s += key + "=" + cfg.text(key) + "\n";
  return s;
}

/// The keys whose values differ between two fingerprints ("key=value" lines), with both
/// values: "output.ts_interval (0.1 in the checkpoint, 0.05 now), ..."; empty if equal.
std::string fingerprint_difference(const std::string& then, const std::string& now) {
  const auto parse = [](const std::string& fp) {
    std::map<std::string, std::string> m;
    std::size_t start = 0;
    while (start < fp.size()) {
      auto end = fp.find('\n', start);
      if (end == std::string::npos) end = fp.size();
      const std::string line = fp.substr(start, end - start);
      const auto eq = line.find('=');
      if (eq != std::string::npos) m[line.substr(0, eq)] = line.substr(eq + 1);
      start = end + 1;
    }
    return m;
  };
  const auto a = parse(then), b = parse(now);
  std::vector<std::string> keys;
  for (const auto& [k, v] : a)
    if (b.contains(k) ? b.at(k) != v : !unrecorded_value(k, v)) keys.push_back(k);
  for (const auto& [k, v] : b)
    if (!a.contains(k) && !unrecorded_value(k, v)) keys.push_back(k);
  std::string s;
  for (const auto& k : keys) {
    const auto shown = [](const std::map<std::string, std::string>& m, const std::string& key) {
      const auto it = m.find(key);
      if (it == m.end()) return std::string("not recorded");
      return it->second.size() > 80 ? it->second.substr(0, 77) + "..." : it->second;
    };
    s += fmt::format("{}{} ({} in the checkpoint, {} now)", s.empty() ? "" : ", ", k, shown(a, k), shown(b, k));
  }
  return s;
}

std::string shared_cores_warning(int threads, int cores, double busy, const std::string& wait_policy) {
  std::string policy = wait_policy;
  std::transform(policy.begin(), policy.end(), policy.begin(), [](unsigned char ch) { return std::tolower(ch); });
  if (threads <= 1 || policy == "passive" || !(busy > cores - threads + 0.5)) return "";
  return fmt::format("run.threads: {} threads on {} cores while other processes keep about {:.1f} of them busy: "
                     "under OpenMP's default wait policy{} the threads spin at every barrier against them, which "
                     "took 8.8x the wall time of OMP_WAIT_POLICY=passive in docs/performance.md; set "
                     "OMP_WAIT_POLICY=passive or fewer threads (run.threads = 1)",
                     threads, cores, busy, wait_policy.empty() ? "" : fmt::format(" (OMP_WAIT_POLICY={})", wait_policy));
}

void use_threads(int threads) {
  if (threads > 0) omp_set_num_threads(threads);  // 0: OpenMP's own count (OMP_NUM_THREADS, else all cores)
  const int cores = omp_get_num_procs(), n = omp_get_max_threads();
  if (n <= 1) return;
  // Other processes' load: the smaller of the 1-minute load average (which still holds a command
  // that just ended, e.g. this program's own fill) and the threads runnable right now besides this one.
  std::ifstream in("/proc/loadavg");
  double load1 = 0, load5 = 0, load15 = 0;
  long running = 0;
  char slash = 0;
  if (!(in >> load1 >> load5 >> load15 >> running >> slash) || slash != '/') return;
  const double busy = std::min(load1, static_cast<double>(running - 1));
  const char* policy = std::getenv("OMP_WAIT_POLICY");
  if (const std::string w = shared_cores_warning(n, cores, busy, policy ? policy : ""); !w.empty())
    std::cerr << "warning: " << w << "\n";
}

}  // namespace ws::dem::scene
