// SPDX-License-Identifier: GPL-3.0-or-later
#include "dem/scene/run.hpp"

#include <omp.h>
#include <signal.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <string_view>
#include <vector>

#include "common/checksum.hpp"
#include "common/error.hpp"
#include "common/h5.hpp"
#include "common/scratch.hpp"
#include "dem/cg/accumulator.hpp"
#include "dem/cg/snapshot.hpp"
#include "dem/engine.hpp"
#include "dem/io/progress.hpp"
#include "dem/io/state_io.hpp"
#include "dem/io/vtu.hpp"
#include "dem/io/xdmf.hpp"
#include "dem/scene/fill.hpp"
#include "dem/scene/params.hpp"
#include "common/scene_schema.hpp"
#include "dem/validate.hpp"
#include "wetshear_version.hpp"

namespace ws::dem::scene {
namespace {

std::atomic<int> g_stop_signal{0};  // set by request_stop() (signal handler), read once per step
static_assert(std::atomic<int>::is_always_lock_free, "request_stop() runs in a signal handler");
std::atomic<bool> g_computing{false};  // set by start_compute(); before it a signal ends the process
static_assert(std::atomic<bool>::is_always_lock_free, "read by the signal handler");

/// The run's time series (docs/physics.md §9), one row every output.ts_interval.
struct TimeSeries {
  std::vector<double> t, angle, torque_outer, torque_inner, torque_net, kinetic_energy, mean_overlap;
  std::vector<double> n_contacts, n_bridges;

  struct Column {
    const char* name;
    std::vector<double> TimeSeries::*member;
    const char* unit;
    const char* description;
  };
  static const std::vector<Column>& columns() {
    static const std::vector<Column> c = {
        {"t", &TimeSeries::t, "s", "time since the rotation started"},
        {"rotation_angle", &TimeSeries::angle, "rad", "angle turned by the outer part"},
        {"torque_outer", &TimeSeries::torque_outer, "N m",
         "z torque of the outer (rotating) wall particles on the material, scaled to the full ring (E9)"},
        {"torque_inner", &TimeSeries::torque_inner, "N m",
         "z torque of the inner (static) wall particles on the material, scaled to the full ring (E9)"},
        {"torque_net", &TimeSeries::torque_net, "N m", "torque_outer - torque_inner (E9)"},
        {"kinetic_energy", &TimeSeries::kinetic_energy, "J", "of the free particles in the simulated wedge"},
        {"n_contacts", &TimeSeries::n_contacts, "1", "pairs with overlap >= 0"},
        {"n_bridges", &TimeSeries::n_bridges, "1", "pairs with an adhesive bridge (C_L)"},
        {"mean_overlap", &TimeSeries::mean_overlap, "m", "mean overlap of touching pairs"},
    };
    return c;
  }
  void write(h5::Group& g) const {
    for (const auto& c : columns()) g.write(c.name, this->*c.member, c.unit, c.description);
    g.attach_scales({"t"});  // t is the dimension scale of every column (h5py .dims, xarray)
  }
  void read(const h5::Group& g) {
    for (const auto& c : columns()) this->*c.member = g.read(c.name);
  }
};

template <class Law>
void record_row(const Engine<Law>& e, const SceneParams& sp, TimeSeries& ts) {
  const PairStats st = e.stats();
  const double ring = 2.0 * std::numbers::pi / sp.geom.Phi;  // E9: scale to the full ring
  ts.t.push_back(e.time());
  ts.angle.push_back(sp.omega_rot * e.time());
  ts.torque_outer.push_back(ring * st.wall_torque[kOuter]);
  ts.torque_inner.push_back(ring * st.wall_torque[kInner]);
  ts.torque_net.push_back(ring * (st.wall_torque[kOuter] - st.wall_torque[kInner]));
  ts.kinetic_energy.push_back(e.kinetic_energy());
  ts.n_contacts.push_back(static_cast<double>(st.contacts));
  ts.n_bridges.push_back(static_cast<double>(st.bridges));
  ts.mean_overlap.push_back(st.contacts ? st.overlap_sum / static_cast<double>(st.contacts) : 0.0);
}

/// Per-particle counts of touching contacts and bridges.
template <class Law>
void per_particle_counts(const Engine<Law>& e, std::vector<std::uint16_t>& coord, std::vector<std::uint16_t>& bridges) {
  const auto& nl = e.neighbours();
  const std::size_t n = e.particles().size();
  coord.assign(n, 0);
  bridges.assign(n, 0);
  for (std::size_t k = 0; k < nl.pairs.size(); ++k) {
    const auto& r = e.results()[k];
    if (r.touching) {
      ++coord[nl.pairs[k].a];
      ++coord[nl.pairs[k].b];
    }
    if (nl.history[k].bridge) {
      ++bridges[nl.pairs[k].a];
      ++bridges[nl.pairs[k].b];
    }
  }
}

/// What the outputs of a step reuse: the coarse-graining's views, the per-particle counts.
struct OutputScratch {
  std::vector<std::uint8_t> is_free;
  std::vector<std::uint16_t> coord, bridges;
  std::vector<cg::ContactView> contacts;
};

/// Hand one snapshot to the coarse-graining (§6): plain views, each pair once with
/// a free particle as i, in i's frame.
template <class Law>
void add_cg_snapshot(const Engine<Law>& e, cg::Accumulator& acc, OutputScratch& scratch,
                     const std::optional<std::filesystem::path>& keep_dir) {
  auto& [is_free, coord, bridges, contacts] = scratch;
  const auto& p = e.particles();
  const auto& nl = e.neighbours();
  const auto& per = e.periodicity();
  is_free.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) is_free[i] = p.is_free(i) ? 1 : 0;
  per_particle_counts(e, coord, bridges);
  contacts.clear();
  for (std::size_t k = 0; k < nl.pairs.size(); ++k) {
    const PairResult& r = e.results()[k];
    if (!r.interacting) continue;
    const Pair& q = nl.pairs[k];
    cg::ContactView c;
    if (p.is_free(q.a)) {
      c.i = q.a;
      c.j = q.b;
      c.xi = p.pos[q.a];
      c.xj = per.rotation(q.image)(p.pos[q.b]);
      c.contact_point = r.contact_point;
      c.force = r.force;
    } else {  // a is a wall particle: describe the pair from the free b, in b's frame
      const RotZ R = per.rotation(-q.image);
      c.i = q.b;
      c.j = q.a;
      c.xi = p.pos[q.b];
      c.xj = R(p.pos[q.a]);
      c.contact_point = R(r.contact_point);
      c.force = -R(r.force);
    }
    c.touching = r.touching;
    contacts.push_back(c);
  }
  cg::ParticleView view{p.pos, p.vel, p.mass, p.radius, is_free, bridges};
  if (acc.add(view, contacts, e.time()) && keep_dir) {
    // One small file per snapshot, written atomically; gathered into the run file at the end.
    std::filesystem::create_directories(*keep_dir);
    h5::Writer w(*keep_dir / (cg::snapshot_name(static_cast<std::size_t>(acc.n_snapshots() - 1)) + ".h5"));
    cg::write_snapshot(w.root(), view, contacts, e.time());
    w.commit();
  }
}

/// One ParaView snapshot at the engine's current step: particles (.vtu) and, when asked,
/// the contact network (.vtp), both listed in the .pvd series (parts 0 and 1).
template <class Law>
void write_vtk_snapshot(const Engine<Law>& e, const SceneParams& sp, const std::filesystem::path& dir,
                        const std::string& stem, OutputScratch& scratch, std::vector<io::PvdEntry>& series,
                        const std::filesystem::path& pvd) {
  std::vector<std::uint16_t>& coord = scratch.coord;
  std::vector<std::uint16_t>& bridges = scratch.bridges;
  std::filesystem::create_directories(dir);
  per_particle_counts(e, coord, bridges);
  io::write_vtu(dir / (stem + ".vtu"), e.particles(), coord, bridges, e.time());
  series.push_back({e.time(), (dir.filename() / (stem + ".vtu")).string(), 0});
  if (sp.snapshot_contacts) {
    const auto& p = e.particles();
    const auto& nl = e.neighbours();
    std::vector<io::ContactLine> lines;
    for (std::size_t k = 0; k < nl.pairs.size(); ++k) {
      const PairResult& r = e.results()[k];
      if (!r.interacting) continue;
      const Pair& q = nl.pairs[k];
      io::ContactLine c;
      c.a = p.pos[q.a];
      c.b = e.periodicity().rotation(q.image)(p.pos[q.b]);
      c.f_normal = r.f_normal;
      c.f_tangential = std::sqrt(std::max(0.0, dot(r.force, r.force) - r.f_normal * r.f_normal));
      c.overlap = r.delta;
      c.id_a = p.id[q.a];
      c.id_b = p.id[q.b];
      c.touching = r.touching ? 1 : 0;
      c.bridge = nl.history[k].bridge ? 1 : 0;
      lines.push_back(c);
    }
    io::write_contacts_vtp(dir / (stem + ".vtp"), lines, e.time());
    series.push_back({e.time(), (dir.filename() / (stem + ".vtp")).string(), 1});
  }
  io::write_pvd(pvd, series);
}

}  // namespace

void write_run_attributes(h5::Group& root, const config::Config& cfg, const std::string& scene, double wall,
                          double cpu, double particle_steps_per_s) {
  root.attr("wetshear_version", kVersion);
  root.attr("git", kGitDescribe);
  root.attr("git_hash", kGitHash);
  root.attr("git_dirty", kGitDirty);
  root.attr("scene", scene);
  root.attr("scene_name", cfg.str("scene.name"));
  root.attr("seed", cfg.integer("run.seed"));
  root.attr("wall_time", wall, "s");
  root.attr("cpu_time", cpu, "s");  // all threads
  root.attr("threads", static_cast<long long>(omp_get_max_threads()));
  root.attr("deterministic", cfg.boolean("run.deterministic"));
  root.attr("particle_steps_per_s", particle_steps_per_s, "1/s");
}

namespace {
/// Every scene key with its type as the run file stores it: reals and integers as numbers (with
/// their unit), booleans, everything else (strings, "auto") as its text.
template <class Real, class Integer, class Boolean, class Text>
void for_each_scene_key(const config::Config& cfg, Real real, Integer integer, Boolean boolean, Text text) {
  const config::Schema& schema = scene_schema();
  for (const auto& [key, value] : cfg.values()) {
    if (unrecorded_default(cfg, key)) continue;  // as the files written before the key
    const config::Key* k = schema.find(key);
    if (k && k->type == config::Type::Real && !value.is_auto) real(key, cfg.real(key), k->unit);
    else if (k && k->type == config::Type::Integer && !value.is_auto)
      integer(key, cfg.integer(key), k->unit.empty() ? std::string("1") : k->unit);
    else if (k && k->type == config::Type::Boolean) boolean(key, cfg.boolean(key));
    else text(key, cfg.text(key));
  }
}
}  // namespace

void write_scene_keys(h5::Group& g, const config::Config& cfg) {
  for_each_scene_key(
      cfg, [&](const std::string& k, double v, const std::string& u) { g.attr(k, v, u); },
      [&](const std::string& k, long long v, const std::string& u) { g.attr(k, v, u); },
      [&](const std::string& k, bool v) { g.attr(k, v); }, [&](const std::string& k, const std::string& v) { g.attr(k, v); });
}

nlohmann::json scene_keys_json(const config::Config& cfg) {
  nlohmann::json j = nlohmann::json::object();
  const auto number = [&](const std::string& k, auto v, const std::string&) { j[k] = v; };
  for_each_scene_key(cfg, number, number, [&](const std::string& k, bool v) { j[k] = v; },
                     [&](const std::string& k, const std::string& v) { j[k] = v; });
  return j;
}

namespace {

void write_parameters(h5::Group& g, const config::Config& cfg, const SceneParams& sp, const Packing& pk) {
  write_scene_keys(g, cfg);
  g.attr("d_p", sp.d_p, "m");
  g.attr("rho", sp.rho, "kg/m^3");
  g.attr("g", kGravity, "m/s^2");
  g.attr("f_g", sp.scales().force(), "N");
  g.attr("R_o", sp.geom.R_o, "m");
  g.attr("R_i", sp.geom.R_i, "m");
  g.attr("R_s", sp.geom.R_s, "m");
  g.attr("H", sp.geom.H, "m");
  g.attr("Phi", sp.geom.Phi, "rad");
  g.attr("omega_rot", sp.omega_rot, "rad/s");
  g.attr("f_max", sp.f_max(), "N");
  g.attr("S_c", sp.rupture(), "m");
  g.attr("dt", sp.dt, "s");
  g.attr("t_col", sp.t_col, "s");
  g.attr("dt_limit", sp.dt_limit, "s");
  g.attr("n_free", static_cast<long long>(pk.n_free), "1");
  g.attr("n_wall", static_cast<long long>(pk.n_wall), "1");
  g.attr("bed_height", pk.bed_height, "m");
  g.attr("solid_fraction_settled", pk.solid_fraction, "1");
  g.attr("settle_time", pk.settle_time, "s");
  g.attr("settle_hit_cap", pk.hit_cap);
}

/// The physical sanity guard of the time loop (docs/reliability.md): a run that leaves the
/// possible ends with UnphysicalState (exit 3) and no run file, instead of a file marked
/// complete. Checked on every time-series row and before each checkpoint (O(N), cheap).
///  - the kinetic energy of the free particles may not exceed 10 times what gravity (their
///    fall to the bottom), the drive (each at twice the outer wall's speed) and adhesion (a
///    bridge force f_max over S_c + d_max per bridge, 6 bridges per particle) can supply;
///  - every free particle stays in the cell's bounding box (one d_max outside the walls and
///    the bottom; below three times the shells' height plus the height the drive can throw);
///  - positions and velocities are finite.
class SanityGuard {
 public:
  SanityGuard(const SceneParams& sp, const Particles& p) {
    const double v_drive = 2.0 * sp.omega_rot * sp.geom.R_o;
    const double adhesion = 6.0 * sp.f_max() * (sp.rupture() + sp.d_max);
    double grav = 0, drive = 0, adh = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!p.is_free(i)) continue;
      grav += p.mass[i] * kGravity * (std::max(p.pos[i].z, 0.0) + sp.d_max);
      drive += 0.5 * p.mass[i] * v_drive * v_drive;
      adh += adhesion;
    }
    ke_max_ = 10.0 * (grav + drive + adh);
    r_lo_ = sp.geom.R_i > 0 ? sp.geom.R_i - sp.d_max : -1.0;
    r_hi_ = sp.geom.R_o + sp.d_max;
    z_lo_ = -sp.d_max;
    z_hi_ = 3.0 * (sp.geom.H + 2.0 * sp.d_max) + v_drive * v_drive / kGravity;
  }
  void check(const Particles& p, double ke, double t) const {
    if (!std::isfinite(ke) || ke > ke_max_)
      throw UnphysicalState(fmt::format(
          "at t = {:.6g} s the kinetic energy of the free particles is {:.4g} J, above {:.4g} J (10 times what gravity, "
          "the drive and adhesion can supply); the time step is too large for these forces (e.g. linear.fmax, "
          "linear.kc, contact.k) or the forces are too large for the particles", t, ke, ke_max_));
    for (std::size_t i = 0; i < p.size(); ++i) {
      if (!p.is_free(i)) continue;
      const Vec3& x = p.pos[i];
      const double r = std::hypot(x.x, x.y);
      if (!std::isfinite(r) || !std::isfinite(x.z) || !std::isfinite(norm2(p.vel[i])))
        throw UnphysicalState(fmt::format("at t = {:.6g} s particle {} has a non-finite position or velocity", t, p.id[i]));
      if (r < r_lo_ || r > r_hi_ || x.z < z_lo_ || x.z > z_hi_)
        throw UnphysicalState(fmt::format("at t = {:.6g} s particle {} is at r = {:.4g} m, z = {:.4g} m, outside the cell "
                                          "(r in [{:.4g}, {:.4g}] m, z in [{:.4g}, {:.4g}] m)",
                                          t, p.id[i], r, x.z, std::max(r_lo_, 0.0), r_hi_, z_lo_, z_hi_));
    }
  }

 private:
  double ke_max_ = 0, r_lo_ = 0, r_hi_ = 0, z_lo_ = 0, z_hi_ = 0;
};

/// What a failed run removes: its VTU snapshots (OUT.pvd, OUT_vtu/) if it wrote any, its
/// kept coarse-graining snapshots unless a checkpoint still needs them, and, after the
/// sanity guard stopped it, the checkpoint too (resuming would only repeat the blow-up).
struct FailedRunCleanup {
  std::filesystem::path out, ckpt, pvd, vtu_dir;
  std::optional<std::filesystem::path> keep_dir;
  bool wrote_vtu = false, unphysical = false, done = false;
  ~FailedRunCleanup() {
    if (done) return;
    std::error_code ec;
    if (wrote_vtu) {
      std::filesystem::remove(pvd, ec);
      std::filesystem::remove_all(vtu_dir, ec);
    }
    if (unphysical) std::filesystem::remove(ckpt, ec);
    if (keep_dir && !std::filesystem::exists(ckpt, ec)) std::filesystem::remove_all(*keep_dir, ec);
  }
};

cg::Grid cg_grid(const SceneParams& sp) {
  return {sp.geom.R_i + 0.5 * sp.cg_spacing, sp.geom.R_o, 0.0, sp.geom.H + sp.d_p, sp.cg_spacing};
}
cg::Options cg_options(const SceneParams& sp) {
  cg::Options o;
  o.kernel = cg::kernel_from_name(sp.cg_kernel);
  o.width = sp.cg_width;
  o.wedge_angle = sp.geom.Phi;
  o.t_start = sp.cg_t_start;
  o.t_end = sp.t_end + 0.5 * sp.dt;
  return o;
}

std::uint64_t shear_steps(const SceneParams& sp) {
  return static_cast<std::uint64_t>(std::ceil(sp.t_end / sp.dt - 1e-9));
}

/// Every how many steps a run records a time-series row, a coarse-graining snapshot and a VTK
/// snapshot (snap 0: none), and its last step.
struct ShearCadence {
  std::uint64_t end, ts, cg, snap;
  explicit ShearCadence(const SceneParams& sp)
      : end(shear_steps(sp)), ts(steps_of(sp.ts_interval, sp.dt)), cg(steps_of(sp.cg_interval, sp.dt)),
        snap(sp.snapshot_interval > 0 ? steps_of(sp.snapshot_interval, sp.dt) : 0) {}
  static std::uint64_t steps_of(double interval, double dt) {
    return std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(interval / dt)));
  }
  bool vtk(std::uint64_t k) const { return snap && (k % snap == 0 || k == end); }
  /// Step k writes some output (its pair results are kept).
  bool output(std::uint64_t k) const { return k % ts == 0 || k % cg == 0 || vtk(k); }
};

/// The smooth safety walls behind the rough shells (walls.hpp).
SmoothWalls shear_walls(const SceneParams& sp) { return {true, sp.geom.R_i, sp.geom.R_o, 0.0, sp.normal()}; }

/// What a split-bottom run carries through its time loop and into its checkpoints.
template <class Law>
struct ShearState {
  explicit ShearState(const SceneParams& sp) : acc(cg_grid(sp), cg_options(sp)) {}
  std::optional<Engine<Law>> engine;
  TimeSeries ts;
  cg::Accumulator acc;
  Packing pk;
  double wall_before = 0.0, cpu_before = 0.0;  ///< wall and CPU time of earlier attempts (resumed runs)
};

/// The engine and the rest of s from the checkpoint (written with the fingerprint fp, else
/// InputError naming the keys that differ).
template <class Law>
void resume_shear(ShearState<Law>& s, const Law& law, const SceneParams& sp, const RunOptions& opts,
                  const std::string& fp) {
  const auto ckpt = checkpoint_path(opts.out);
  h5::Reader r(ckpt);
  const auto& root = r.root();
  const std::string differ = fingerprint_difference(root.attr_string("fingerprint"), fp);
  if (!differ.empty())
    throw InputError(fmt::format("checkpoint {} was written with other settings: {}; resume with the settings it "
                                 "was written with, or start afresh with --no-resume (keys a resume may change: "
                                 "run.threads, output.checkpoint_interval)",
                                 ckpt.string(), differ));
  s.engine.emplace(law, io::read_state(root.open_group("state")), Periodicity(sp.geom.Phi), shear_walls(sp),
                   engine_settings(sp, Stage::Shear));
  s.ts.read(root.open_group("timeseries"));
  s.acc = cg::Accumulator::load(root.open_group("cg"));
  read_packing_info(root, s.pk);
  s.wall_before = root.attr_real("wall_time");
  s.cpu_before = root.has_attr("cpu_time") ? root.attr_real("cpu_time") : 0.0;
  if (opts.progress) std::cerr << fmt::format("resuming {} at t = {:.6g} s\n", opts.out.string(), s.engine->time());
}

/// The engine on the packing (--packing, else filled now), at rest, and the time series' first row.
template <class Law>
void start_shear(ShearState<Law>& s, const Law& law, const config::Config& cfg, const SceneParams& sp,
                 const RunOptions& opts) {
  io::Progress fill_progress("fill (settling, capped at fill.t_max)", opts.progress, "sim s/s");
  if (!opts.packing) start_compute();  // the run's own fill: a signal keeps it, in a checkpoint at step 0
  s.pk = opts.packing ? load_packing(*opts.packing, cfg) : make_packing(sp, [&](const std::string&, double t) {
    fill_progress.update(t, sp.fill_t_max, t);
  });
  if (opts.progress && s.pk.hit_cap)
    std::cerr << fmt::format("warning: settling hit fill.t_max = {} s before the kinetic energy criterion\n",
                             sp.fill_t_max);
  Particles p = s.pk.particles;
  for (auto& v : p.vel) v = Vec3{};
  for (auto& w : p.omega) w = Vec3{};
  validate_particles(p);  // radii, finite positions, no start overlaps beyond kMaxStartOverlap of d
  s.engine.emplace(law, std::move(p), Periodicity(sp.geom.Phi), shear_walls(sp), engine_settings(sp, Stage::Shear));
  record_row(*s.engine, sp, s.ts);
}

template <class Law>
void write_shear_checkpoint(const ShearState<Law>& s, const std::filesystem::path& ckpt, const std::string& fp,
                            const LoopClock& clock) {
  h5::Writer w(ckpt);
  auto& root = w.root();
  root.attr("fingerprint", fp);
  write_packing_info(root, s.pk);
  root.attr("wall_time", clock.wall_total(), "s");
  root.attr("cpu_time", clock.cpu_total(), "s");
  auto sg = root.create_group("state");
  io::write_state(sg, s.engine->state());
  auto tg = root.create_group("timeseries");
  s.ts.write(tg);
  auto cgg = root.create_group("cg");
  s.acc.save(cgg);
  w.commit();
}

/// The run file: parameters, time series, fields, kept snapshots; completion mark last
/// (h5::Writer). packing_sha: of the --packing file when the run started; wall, cpu: of all
/// attempts [s]; rate: particle-steps per second of this one.
template <class Law>
void write_shear_run_file(const ShearState<Law>& s, const config::Config& cfg, const SceneParams& sp,
                          const RunOptions& opts, const std::string& packing_sha,
                          const std::optional<std::filesystem::path>& keep_dir, double wall, double cpu, double rate) {
  const Engine<Law>& e = *s.engine;
  h5::Writer w(opts.out);
  auto& root = w.root();
  write_run_attributes(root, cfg, "split-bottom", wall, cpu, rate);  // CPU: shear loop only
  root.attr("packing", opts.packing ? opts.packing->string() : kNoPacking);  // the --packing file as given
  root.attr("packing_sha256", packing_sha);
  auto pg = root.create_group("parameters");
  write_parameters(pg, cfg, sp, s.pk);
  auto tg = root.create_group("timeseries");
  s.ts.write(tg);
  auto fin = root.create_group("final");
  fin.attr("description", "particle state at the end of the run (SI; kind 0 free, 1 fixed, 2 rotating)");
  fin.attr("t", e.time(), "s");
  io::write_particles(fin, e.particles());
  if (s.acc.n_snapshots() > 0) {
    auto fg = root.create_group("fields");
    cg::write_fields(fg, s.acc.finish());
  } else if (opts.progress) {
    std::cerr << "warning: no coarse-graining snapshot in [cg.t_start, time.t_end]; the run file has no /fields\n";
  }
  if (keep_dir) {
    auto sg = root.create_group("snapshots");
    for (long long k = 0; k < s.acc.n_snapshots(); ++k) {
      const std::string name = cg::snapshot_name(static_cast<std::size_t>(k));
      h5::Reader r(*keep_dir / (name + ".h5"));
      const cg::Snapshot snap = cg::read_snapshot(r.root());
      auto g = sg.create_group(name);
      cg::write_snapshot(g, snap.view(), snap.contacts, snap.time);
    }
  }
  w.commit();
}

/// The VTK snapshots a resumed run wrote before its interruption, listed again for the .pvd.
void list_vtk_snapshots(const std::filesystem::path& vtu_dir, std::uint64_t every_snap, std::uint64_t steps, double dt,
                        std::vector<io::PvdEntry>& snaps) {
  for (std::uint64_t j = 0; j * every_snap <= steps; ++j)
    for (const auto& [ext, part] : {std::pair{".vtu", 0}, std::pair{".vtp", 1}}) {
      const std::string name = fmt::format("snap_{:07d}{}", j, ext);
      if (std::filesystem::exists(vtu_dir / name))
        snaps.push_back({static_cast<double>(j * every_snap) * dt, (vtu_dir.filename() / name).string(), part});
    }
}

template <class Law>
RunStatus shear(const Law& law, const config::Config& cfg, const SceneParams& sp, const RunOptions& opts) {
  const auto ckpt = checkpoint_path(opts.out);
  // The packing's checksum in the fingerprint: another file, or the same name with other
  // content, is another run.
  const std::string packing_sha = opts.packing ? sha256_file(*opts.packing) : kNoPacking;
  const std::string fp =
      fingerprint(cfg, [](const std::string& k) { return !may_change_on_resume(k); }) + "packing_sha256=" + packing_sha + "\n";
  const ShearCadence every(sp);
  ShearState<Law> s(sp);
  if (opts.resume && std::filesystem::exists(ckpt)) resume_shear(s, law, sp, opts, fp);
  else start_shear(s, law, cfg, sp, opts);
  Engine<Law>& e = *s.engine;
  start_compute();  // the inputs are read and checked; from here on a signal asks for a checkpoint

  const auto vtu_dir = std::filesystem::path(opts.out.string() + "_vtu");
  const std::filesystem::path pvd = opts.out.string() + ".pvd";
  std::optional<std::filesystem::path> keep_dir;
  if (sp.keep_snapshots) keep_dir = opts.out.string() + "_snapshots";
  FailedRunCleanup cleanup{opts.out, ckpt, pvd, vtu_dir, keep_dir};
  std::error_code rm_ec;
  if (e.steps() == 0 && keep_dir) std::filesystem::remove_all(*keep_dir, rm_ec);  // of a run killed before its checkpoint
  const SanityGuard guard(sp, e.particles());
  auto guarded = [&] {
    try {
      guard.check(e.particles(), e.kinetic_energy(), e.time());
    } catch (const UnphysicalState&) {
      cleanup.unphysical = true;
      throw;
    }
  };
  OutputScratch scratch;
  std::vector<io::PvdEntry> snaps;
  io::Progress progress(opts.out.filename().string(), opts.progress);
  LoopClock clock(opts, sp.checkpoint_wall, s.wall_before, s.cpu_before);
  const std::uint64_t start_steps = e.steps();
  if (every.snap && e.steps() == 0) {  // t = 0 (the constructor's forces and pair results)
    cleanup.wrote_vtu = true;
    write_vtk_snapshot(e, sp, vtu_dir, "snap_0000000", scratch, snaps, pvd);
  } else if (every.snap) {  // resumed: list the snapshots written before the interruption again
    list_vtk_snapshots(vtu_dir, every.snap, e.steps(), sp.dt, snaps);
  }
  while (e.steps() < every.end) {
    if (const int sig = stop_requested()) {  // SIGTERM/SIGINT: keep everything up to this step
      write_shear_checkpoint(s, ckpt, fp, clock);
      return report_stop(sig, opts, e.time(), e.steps(), every.end);
    }
    e.step(every.output(e.steps() + 1));  // keep the pair results only where output reads them
    const std::uint64_t k = e.steps();
    if (k % every.ts == 0) {
      record_row(e, sp, s.ts);
      guarded();
    }
    if (k % every.cg == 0 && e.time() >= sp.cg_t_start)
      add_cg_snapshot(e, s.acc, scratch, keep_dir);
    if (every.vtk(k)) {  // and t_end, also off the interval
      cleanup.wrote_vtu = true;
      write_vtk_snapshot(e, sp, vtu_dir, fmt::format("snap_{:07d}", (k + every.snap - 1) / every.snap), scratch,
                         snaps, pvd);
    }
    if (clock.tick(k)) {
      if (clock.checkpoint_due()) {
        guarded();  // never checkpoint a state past the guard
        write_shear_checkpoint(s, ckpt, fp, clock);
      }
      progress.update(static_cast<double>(k), static_cast<double>(every.end), e.time());
    }
  }
  const double wall = clock.wall(), cpu = clock.cpu();
  const double rate = static_cast<double>(e.steps() - start_steps) * static_cast<double>(e.particles().size()) /
                      std::max(wall, 1e-9);
  guarded();
  write_shear_run_file(s, cfg, sp, opts, packing_sha, keep_dir, s.wall_before + wall, s.cpu_before + cpu, rate);
  cleanup.done = true;
  if (s.acc.n_snapshots() > 0) io::write_fields_xdmf(opts.out);  // RUN.h5.xmf: the fields for ParaView
  std::error_code ec;
  std::filesystem::remove(ckpt, ec);
  if (keep_dir) std::filesystem::remove_all(*keep_dir, ec);
  progress.finish(fmt::format("{} steps in {:.1f} s ({:.3g} particle-steps/s), wrote {}", e.steps(), wall, rate,
                              opts.out.string()));
  return RunStatus::Complete;
}

}  // namespace

void request_stop(int sig) { g_stop_signal.store(sig, std::memory_order_relaxed); }
int stop_requested() { return g_stop_signal.load(std::memory_order_relaxed); }

void start_compute() { g_computing.store(true); }

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = [](int sig) {
    if (g_computing.load()) return request_stop(sig);
    // Still reading and checking the inputs: nothing to keep, so end now (a read that hangs
    // must not hold the process), removing the output lock (async-signal-safe: ws::exit_now).
    static constexpr std::string_view term = "wetshear-dem: stopped by SIGTERM before any compute; nothing written; "
                                             "the same command starts the run (exit 75)\n";
    static constexpr std::string_view intr = "wetshear-dem: stopped by SIGINT before any compute; nothing written; "
                                             "the same command starts the run (exit 75)\n";
    static_assert(kExitInterrupted == 75, "the messages above name the exit code");
    const std::string_view m = sig == SIGINT ? intr : term;
    exit_now(m.data(), m.size(), kExitInterrupted);
  };
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;  // a second Ctrl-C ends the process at once (the last checkpoint stays valid)
  for (const int sig : {SIGTERM, SIGINT}) ::sigaction(sig, &sa, nullptr);
}

std::filesystem::path checkpoint_path(const std::filesystem::path& out) { return out.string() + ".ckpt"; }

std::vector<std::filesystem::path> run_sidecars(const std::filesystem::path& out) {
  const std::string o = out.string();
  return {checkpoint_path(out), io::xdmf_path(out), o + ".pvd", o + "_vtu", o + "_snapshots"};
}

LoopClock::LoopClock(const RunOptions& opts, double interval, double wall_before, double cpu_before)
    : every_(opts.checkpoint_every_steps), interval_(interval), wall_before_(wall_before), cpu_before_(cpu_before),
      cpu0_(io::process_cpu_seconds()), t0_(Clock::now()), last_(t0_) {}

bool LoopClock::checkpoint_due() {
  const auto now = Clock::now();
  if (!every_ && !(std::chrono::duration<double>(now - last_).count() > interval_)) return false;
  last_ = now;
  return true;
}

double LoopClock::cpu() const { return io::process_cpu_seconds() - cpu0_; }

RunStatus report_stop(int sig, const RunOptions& opts, double t, std::uint64_t step, std::uint64_t steps) {
  std::cerr << fmt::format("{}: stopped by {} at t = {:.6g} s (step {} of {}); checkpoint {} written; the same "
                           "command resumes (exit {})\n",
                           opts.out.filename().string(), sig == SIGINT ? "SIGINT" : "SIGTERM", t, step, steps,
                           checkpoint_path(opts.out).string(), kExitInterrupted);
  return RunStatus::Interrupted;
}

RunStatus run_split_bottom(const config::Config& cfg, const RunOptions& opts) {
  const SceneParams sp = params_from(cfg);
  use_threads(sp.threads);
  return std::visit([&](const auto& law) { return shear(law, cfg, sp, opts); }, sp.contact);
}

Plan plan_run(const config::Config& cfg, const std::optional<std::filesystem::path>& packing) {
  const SceneParams sp = params_from(cfg);
  Plan p;
  p.steps = shear_steps(sp);
  p.fill_free = insert_count(sp);
  p.fill_steps_max = static_cast<std::uint64_t>(std::ceil(sp.fill_t_max / sp.fill_dt));
  p.threads = sp.threads;
  p.checkpoint_interval = sp.checkpoint_wall;
  if (packing) {
    const Packing pk = load_packing(*packing, cfg);
    p.free = pk.n_free;
    p.wall = pk.n_wall;
    p.from_packing = true;
  } else {
    p.free = p.fill_free;
    // random sequential addition: quick, and exact; shells cut from a bed: estimated
    p.wall = sp.fill_walls == "shells" ? shell_wall_estimate(sp) : build_walls(sp, sp.seed).size();
  }
  return p;
}

// Per-item sizes of the estimate. Measured: the resident memory of a fill grows by 0.4-0.5 KiB
// per particle (tiny 541, quick 6173, paper 14273 particles); a run adds the pair history and
// the per-pair results, so 1 KiB per particle is the estimate. The field grid: the accumulators
// of every field (about 30 doubles per node, sums and squares). Snapshots: a kept one holds
// positions, velocities and contacts (about 300 B per particle); a VTU pair about 200 B.
constexpr double kBytesPerParticle = 1024, kBytesPerNode = 30 * 8 * 2, kBytesPerKeptSnapshotParticle = 300,
                 kBytesPerVtuParticle = 200, kBaseMemory = 64.0 * 1024 * 1024;

Resources estimate_resources(const config::Config& cfg, const Plan& plan, bool fill) {
  const SceneParams sp = params_from(cfg);
  const double n = static_cast<double>((fill ? plan.fill_free : plan.free) + plan.wall);
  const cg::Grid g = cg_grid(sp);
  const double nodes = fill ? 0.0 : static_cast<double>(g.nr()) * static_cast<double>(g.nz());
  const double rows = fill ? 0.0 : std::floor(sp.t_end / sp.ts_interval) + 1;
  const double cg_snaps = fill ? 0.0 : std::max(0.0, std::floor((sp.t_end - sp.cg_t_start) / sp.cg_interval) + 1);
  const double vtu_snaps = fill || sp.snapshot_interval <= 0 ? 0.0 : std::floor(sp.t_end / sp.snapshot_interval) + 1;
  Resources r;
  r.memory = kBaseMemory + n * kBytesPerParticle + nodes * kBytesPerNode + rows * 64 * 8;
  r.disk = n * 100 + nodes * kBytesPerNode + rows * 64 * 8 + vtu_snaps * n * kBytesPerVtuParticle +
           (sp.keep_snapshots ? 2 * cg_snaps * n * kBytesPerKeptSnapshotParticle : 0.0);  // the folder, then the run file
  r.detail = fmt::format("{:.3g} particles{}", n,
                         fill ? std::string()
                              : fmt::format(", {:.3g} field-grid nodes, {:.3g} time-series rows, {:.3g} kept snapshots, "
                                            "{:.3g} VTU snapshots", nodes, rows, sp.keep_snapshots ? cg_snaps : 0.0,
                                            vtu_snaps));
  return r;
}

namespace {
/// Physical memory, or the cgroup's limit (v2 memory.max, v1 limit_in_bytes) when lower [bytes].
double machine_memory() {
  double m = static_cast<double>(::sysconf(_SC_PHYS_PAGES)) * static_cast<double>(::sysconf(_SC_PAGESIZE));
  for (const char* f : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    std::ifstream in(f);
    double limit = 0;
    if (in >> limit && limit > 0) m = std::min(m, limit);  // "max" (no limit) does not parse
  }
  return m;
}
}  // namespace

void check_resources(const config::Config& cfg, const std::optional<std::filesystem::path>& packing,
                     const std::filesystem::path& out, bool fill, std::optional<double> memory_gib,
                     std::optional<double> disk_gib) {
  constexpr double GiB = 1024.0 * 1024 * 1024;
  for (const auto& [name, v] : {std::pair{"--memory", memory_gib}, std::pair{"--disk", disk_gib}})
    if (v && !(std::isfinite(*v) && *v > 0))
      throw InputError(fmt::format("{} {}: allowed a number of GiB > 0", name, *v));
  const Resources r = estimate_resources(cfg, plan_run(cfg, fill ? std::nullopt : packing), fill);
  const double mem = memory_gib ? *memory_gib * GiB : machine_memory();
  std::vector<std::string> errors;
  if (r.memory > mem)
    errors.push_back(fmt::format("the {} needs about {:.3g} GiB of memory ({}), more than {} ({:.3g} GiB); choose a "
                                 "smaller cell, larger particles or a coarser cg.spacing, or give --memory GIB for a "
                                 "bigger machine", fill ? "fill" : "run", r.memory / GiB, r.detail,
                                 memory_gib ? "--memory gives" : "this machine has", mem / GiB));
  struct statvfs st {};
  const std::filesystem::path dir = out.has_parent_path() ? out.parent_path() : std::filesystem::path(".");
  const double disk = disk_gib ? *disk_gib * GiB
                               : (::statvfs(dir.c_str(), &st) == 0 ? static_cast<double>(st.f_bavail) * st.f_frsize : HUGE_VAL);
  if (r.disk > disk)
    errors.push_back(fmt::format("the {} writes about {:.3g} GiB ({}), more than {} ({:.3g} GiB free at {}); free "
                                 "space, write fewer snapshots, or give --disk GIB", fill ? "fill" : "run", r.disk / GiB,
                                 r.detail, disk_gib ? "--disk gives" : "the file system has", disk / GiB, dir.string()));
  if (!errors.empty()) throw InputError(errors);
}

void fill_split_bottom(const config::Config& cfg, const std::filesystem::path& out, bool progress) {
  const SceneParams sp = params_from(cfg);
  use_threads(sp.threads);
  io::Progress pr("fill (settling, capped at fill.t_max)", progress, "sim s/s");
  const double cpu0 = io::process_cpu_seconds();
  const auto wall0 = std::chrono::steady_clock::now();
  const Packing pk = make_packing(sp, [&](const std::string&, double t) { pr.update(t, sp.fill_t_max, t); });
  try {  // never write a packing that a run would refuse
    validate_particles(pk.particles);
  } catch (const InputError& e) {
    throw InputError("the settled bed fails the start checks of a run (too soft a contact.k for its weight?): " +
                     e.messages().front());
  }
  save_packing(out, pk, cfg, io::process_cpu_seconds() - cpu0,
               std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count());
  pr.finish(fmt::format("{} free + {} wall particles, bed height {:.4g} m (H = {:.4g} m), bulk solid fraction {:.3f}, "
                        "settled in {:.3g} s{}; wrote {}",
                        pk.n_free, pk.n_wall, pk.bed_height, sp.geom.H, pk.solid_fraction, pk.settle_time,
                        pk.hit_cap ? " (hit fill.t_max)" : "", out.string()));
}

}  // namespace ws::dem::scene
