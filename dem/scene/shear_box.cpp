// SPDX-License-Identifier: GPL-3.0-or-later
#include "dem/scene/shear_box.hpp"

#include <fmt/format.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <numbers>
#include <optional>
#include <random>

#include "common/block_average.hpp"
#include "common/error.hpp"
#include "common/h5.hpp"
#include "dem/io/progress.hpp"
#include "dem/io/state_io.hpp"
#include "dem/validate.hpp"

namespace ws::dem::scene {

double mean_pressure(const Sym3& s) { return (s[0] + s[1] + s[2]) / 3.0; }

double shear_invariant(const Sym3& s) {
  const double p = mean_pressure(s);
  const double dx = s[0] - p, dy = s[1] - p, dz = s[2] - p;
  return std::sqrt(0.5 * (dx * dx + dy * dy + dz * dz) + s[3] * s[3] + s[4] * s[4] + s[5] * s[5]);  // E33
}

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kMaxSteps = 1e12;
constexpr double kMaxRows = 1e7;


/// The largest centre-to-centre cut of the box's neighbour list (build(Particles&, LeesEdwards&)).
double largest_cut(const SceneParams& sp) {
  return sp.d_max + sp.max_range() + sp.skin + LeesEdwards::drift_allowance(sp.skin);
}
}  // namespace

BoxParams box_params(const config::Config& c, const SceneParams& sp) {
  BoxParams b;
  std::vector<std::string> errors;
  b.n = static_cast<std::size_t>(c.integer("box.n_particles"));
  b.pressure = c.real("box.pressure") * sp.scales().stress();
  b.inertial_number = c.real("box.inertial_number");
  b.rate = 2.0 * b.inertial_number * std::sqrt(b.pressure / sp.rho) / sp.d_p;  // E57 (gammadot = gammadot_s / 2, E33)
  b.tau_p = c.real("box.barostat_time") * sp.t_col;
  b.phi_start = c.real("box.solid_fraction_start");
  b.strain_end = c.real("box.strain");
  b.strain_steady = c.real("box.strain_steady");
  b.ts_strain = c.real("box.ts_strain");
  const double strain_per_step = b.rate * sp.dt;
  const double steps = b.strain_end / strain_per_step;
  if (!(steps <= kMaxSteps))
    errors.push_back(fmt::format("box.strain = {} at box.inertial_number = {} (du_x/dz = {:.4g} 1/s, dt = {:.4g} s): "
                                 "{:.4g} steps; allowed at most {:.0e}", b.strain_end, b.inertial_number, b.rate, sp.dt,
                                 steps, kMaxSteps));
  b.steps = static_cast<std::uint64_t>(std::ceil(std::min(steps, kMaxSteps) - 1e-9));
  b.every_ts = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(b.ts_strain / strain_per_step)));
  if (!(b.strain_end / b.ts_strain <= kMaxRows))
    errors.push_back(fmt::format("box.ts_strain = {}: {:.4g} rows over box.strain = {}; allowed at most {:.0e}",
                                 b.ts_strain, b.strain_end / b.ts_strain, b.strain_end, kMaxRows));
  const double window_rows = (b.strain_end - b.strain_steady) / std::max(b.ts_strain, strain_per_step);
  if (!(window_rows >= 16.0))
    errors.push_back(fmt::format(
        "box.strain_steady = {} with box.strain = {} and box.ts_strain = {}: {:.3g} time-series rows in the steady "
        "window; the block-averaged errors (E41) need at least 16; allowed box.strain_steady <= {:.4g}",
        b.strain_steady, b.strain_end, b.ts_strain, std::max(window_rows, 0.0),
        b.strain_end - 16.0 * b.ts_strain));
  // The densest box (random close packing, 0.64) must keep every side above twice the cut.
  const double v_mean = sp.mean_volume();
  const double side_min = std::cbrt(static_cast<double>(b.n) * v_mean / 0.64), cut = largest_cut(sp);
  if (!(side_min > 2.0 * cut))
    errors.push_back(fmt::format(
        "box.n_particles = {}: the box side at solid fraction 0.64 would be {:.4g} m, not above twice the neighbour "
        "cut {:.4g} m (d_max + adhesive range + skin, E54); allowed box.n_particles >= {}",
        b.n, side_min, cut, static_cast<long long>(std::ceil(0.64 * std::pow(2.0 * cut, 3) / v_mean)) + 1));
  if (!errors.empty()) throw InputError(errors);
  return b;
}

Particles box_start(const SceneParams& sp, const BoxParams& bp, LeesEdwards& box) {
  std::mt19937_64 rng(sp.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> d(bp.n);
  double volume = 0;
  for (double& x : d) {
    x = sp.d_min + (sp.d_max - sp.d_min) * u(rng);  // the ring's distribution (§4.2)
    volume += kPi / 6.0 * x * x * x;
  }
  std::sort(d.begin(), d.end(), std::greater<>());  // largest first: the small ones fill the gaps (no jamming)
  const double l = std::cbrt(volume / bp.phi_start);
  box = LeesEdwards(l, l, l, bp.rate);
  // Random sequential addition in the periodic cube: cells at least d_max wide.
  const int nc = std::max(1, static_cast<int>(std::floor(l / sp.d_max)));
  std::vector<std::vector<std::uint32_t>> cells(static_cast<std::size_t>(nc) * nc * nc);
  auto cell = [&](double v) { return std::clamp(static_cast<int>(std::floor((v / l + 0.5) * nc)), 0, nc - 1); };
  auto wrap = [&](double v) { return v - l * std::round(v / l); };
  Particles p;
  p.reserve(bp.n);
  for (std::size_t i = 0; i < bp.n; ++i) {
    const double r = 0.5 * d[i];
    for (long attempt = 0;; ++attempt) {
      if (attempt > 100000)
        throw InputError(fmt::format("box.solid_fraction_start = {}: no free place for particle {} of {} after 1e5 "
                                     "tries; allowed a lower start fraction", bp.phi_start, i, bp.n));
      const Vec3 x{l * (u(rng) - 0.5), l * (u(rng) - 0.5), l * (u(rng) - 0.5)};
      const int cx = cell(x.x), cy = cell(x.y), cz = cell(x.z);
      bool free = true;
      const int span = nc >= 3 ? 1 : 0;
      for (int dz = -span; dz <= span && free; ++dz)
        for (int dy = -span; dy <= span && free; ++dy)
          for (int dx = -span; dx <= span && free; ++dx) {
            const auto& list = nc >= 3 ? cells[static_cast<std::size_t>(
                                             (((cz + dz + nc) % nc) * nc + (cy + dy + nc) % nc) * nc + (cx + dx + nc) % nc)]
                                       : cells[0];
            for (const std::uint32_t j : list) {
              const Vec3 dd{wrap(x.x - p.pos[j].x), wrap(x.y - p.pos[j].y), wrap(x.z - p.pos[j].z)};
              const double c = r + p.radius[j];
              if (norm2(dd) < c * c) {
                free = false;
                break;
              }
            }
          }
      if (!free) continue;
      const std::size_t k = p.add(x, r, sp.rho);
      p.vel[k] = box.profile(x);  // the linear profile at the start (E54)
      cells[nc >= 3 ? static_cast<std::size_t>((cz * nc + cy) * nc + cx) : 0].push_back(static_cast<std::uint32_t>(k));
      break;
    }
  }
  return p;
}

namespace {

/// The box's time series (docs/run-file.md, shear box), one row every box.ts_strain.
struct BoxSeries {
  std::vector<double> t, strain, height, P, tau, shear_stress, sigma_zz, mu_eff, mu_xz, inertial_number,
      solid_fraction, coordination, n_contacts, n_bridges, kinetic_energy, kinetic_pressure, s_xx, s_yy, s_zz, s_xy,
      s_xz, s_yz;
  struct Column {
    const char* name;
    std::vector<double> BoxSeries::*member;
    const char* unit;
    const char* description;
    bool steady;  ///< a steady-state mean is reported
  };
  static const std::vector<Column>& columns() {
    static const std::vector<Column> c = {
        {"t", &BoxSeries::t, "s", "time since the start", false},
        {"strain", &BoxSeries::strain, "1", "imposed shear strain du_x/dz * t", false},
        {"height", &BoxSeries::height, "m", "box height L_z (barostat, E56)", true},
        {"P", &BoxSeries::P, "Pa", "mean pressure tr(sigma)/3 (E33, E55)", true},
        {"tau", &BoxSeries::tau, "Pa", "sqrt(J2) of the deviatoric stress (E33, E55)", true},
        {"shear_stress", &BoxSeries::shear_stress, "Pa", "-sigma_xz: the shear stress on the planes z = const (E55)", true},
        {"sigma_zz", &BoxSeries::sigma_zz, "Pa", "normal stress on the planes z = const (E55)", true},
        {"mu_eff", &BoxSeries::mu_eff, "1", "tau / P (E57)", true},
        {"mu_xz", &BoxSeries::mu_xz, "1", "-sigma_xz / sigma_zz (E57)", true},
        {"inertial_number", &BoxSeries::inertial_number, "1", "I = (du_x/dz / 2) d_p / sqrt(P / rho) (E57)", true},
        {"solid_fraction", &BoxSeries::solid_fraction, "1", "particle volume over box volume", true},
        {"coordination", &BoxSeries::coordination, "1", "2 n_contacts / n (touching contacts per particle)", true},
        {"n_contacts", &BoxSeries::n_contacts, "1", "pairs with overlap >= 0", true},
        {"n_bridges", &BoxSeries::n_bridges, "1", "pairs with an adhesive bridge", true},
        {"kinetic_energy", &BoxSeries::kinetic_energy, "J",
         "of the velocities about the profile, translation and rotation", true},
        {"kinetic_pressure", &BoxSeries::kinetic_pressure, "Pa", "the kinetic part's tr/3 (E55)", true},
        {"stress_xx", &BoxSeries::s_xx, "Pa", "total stress, compression positive (E55)", true},
        {"stress_yy", &BoxSeries::s_yy, "Pa", "total stress (E55)", true},
        {"stress_zz", &BoxSeries::s_zz, "Pa", "total stress (E55)", true},
        {"stress_xy", &BoxSeries::s_xy, "Pa", "total stress (E55)", true},
        {"stress_xz", &BoxSeries::s_xz, "Pa", "total stress (E55); negative under positive shear", true},
        {"stress_yz", &BoxSeries::s_yz, "Pa", "total stress (E55)", true},
    };
    return c;
  }
  void write(h5::Group& g) const {
    for (const auto& c : columns()) g.write(c.name, this->*c.member, c.unit, c.description);
    g.attach_scales({"t"});
  }
  void read(const h5::Group& g) {
    for (const auto& c : columns()) this->*c.member = g.read(c.name);
  }
};

template <class Law>
void record_box_row(const Engine<Law, LeesEdwards>& e, const BoxStress& st, const SceneParams& sp, BoxSeries& ts) {
  const auto& p = e.particles();
  const LeesEdwards& box = e.periodicity();
  const PairStats ps = e.stats();
  const Sym3 s = st.total();
  const double P = mean_pressure(s), tau = shear_invariant(s);
  double vol = 0, ke = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    vol += 4.0 / 3.0 * kPi * p.radius[i] * p.radius[i] * p.radius[i];
    ke += 0.5 * p.mass[i] * norm2(p.vel[i] - box.profile(p.pos[i])) + 0.5 * p.inertia[i] * norm2(p.omega[i]);
  }
  const double n = static_cast<double>(p.size());
  ts.t.push_back(e.time());
  ts.strain.push_back(box.rate() * e.time());
  ts.height.push_back(box.lz());
  ts.P.push_back(P);
  ts.tau.push_back(tau);
  ts.shear_stress.push_back(-s[4]);
  ts.sigma_zz.push_back(s[2]);
  ts.mu_eff.push_back(P > 0 ? tau / P : 0.0);
  ts.mu_xz.push_back(s[2] > 0 ? -s[4] / s[2] : 0.0);
  ts.inertial_number.push_back(P > 0 ? 0.5 * box.rate() * sp.d_p / std::sqrt(P / sp.rho) : 0.0);
  ts.solid_fraction.push_back(vol / box.volume());
  ts.coordination.push_back(2.0 * static_cast<double>(ps.contacts) / n);
  ts.n_contacts.push_back(static_cast<double>(ps.contacts));
  ts.n_bridges.push_back(static_cast<double>(ps.bridges));
  ts.kinetic_energy.push_back(ke);
  ts.kinetic_pressure.push_back(mean_pressure(st.kinetic));
  std::vector<double>* comp[6] = {&ts.s_xx, &ts.s_yy, &ts.s_zz, &ts.s_xy, &ts.s_xz, &ts.s_yz};
  for (std::size_t i = 0; i < 6; ++i) comp[i]->push_back(s[i]);
}

void write_box_state(h5::Group& g, const LeesEdwards::State& b) {
  g.attr("lx", b.lx, "m");
  g.attr("ly", b.ly, "m");
  g.attr("lz", b.lz, "m");
  g.attr("rate", b.rate, "1/s");
  g.attr("offset", b.offset, "m");
  g.attr("offset_build", b.offset_build, "m");
  g.attr("lz_build", b.lz_build, "m");
}
LeesEdwards::State read_box_state(const h5::Group& g) {
  return {g.attr_real("lx"),     g.attr_real("ly"),           g.attr_real("lz"),      g.attr_real("rate"),
          g.attr_real("offset"), g.attr_real("offset_build"), g.attr_real("lz_build")};
}

/// Steady-state means with block-averaged errors (E41) over the rows with strain >= strain_steady;
/// returns the means of mu_eff and P.
std::pair<double, double> write_steady(h5::Group& g, const BoxSeries& ts, const BoxParams& bp, const SceneParams& sp) {
  std::pair<double, double> mu_p{0.0, 0.0};
  // Quantities nonlinear in the stress are those of the window's mean stress tensor (E57; the
  // mean of an instantaneous sqrt(J2) is biased upward by the fluctuations), their errors by
  // the delta method: the block average of f(mean) + [f(mean + eps d_k) - f(mean)] / eps,
  // d_k = sigma_k - mean.
  const std::vector<std::pair<std::vector<double> BoxSeries::*, double (*)(const Sym3&, double)>> of_mean = {
      {&BoxSeries::tau, [](const Sym3& x, double) { return shear_invariant(x); }},
      {&BoxSeries::mu_eff, [](const Sym3& x, double) { return shear_invariant(x) / mean_pressure(x); }},
      {&BoxSeries::mu_xz, [](const Sym3& x, double) { return -x[4] / x[2]; }},
      {&BoxSeries::inertial_number, [](const Sym3& x, double k) { return k / std::sqrt(mean_pressure(x)); }},
  };
  const double i_factor = 0.5 * bp.rate * sp.d_p * std::sqrt(sp.rho);  // I = i_factor / sqrt(P) (E57)
  const std::vector<double> BoxSeries::*comp[6] = {&BoxSeries::s_xx, &BoxSeries::s_yy, &BoxSeries::s_zz,
                                                   &BoxSeries::s_xy, &BoxSeries::s_xz, &BoxSeries::s_yz};
  std::size_t first = 0;
  while (first < ts.strain.size() && ts.strain[first] < bp.strain_steady - 1e-12) ++first;
  g.attr("strain_start", bp.strain_steady, "1");
  g.attr("strain_end", ts.strain.empty() ? 0.0 : ts.strain.back(), "1");
  g.attr("n_rows", static_cast<long long>(ts.strain.size() - first), "1");
  g.attr("description", "steady-state means over strain >= strain_start, with block-averaged standard errors (E41): "
                        "X, X_error, X_plateau (false: the error's plateau was not reached, the series is short); "
                        "tau, mu_eff, mu_xz and inertial_number are those of the mean stress tensor (E57)");
  for (const auto& c : BoxSeries::columns()) {
    if (!c.steady) continue;
    const auto& x = ts.*c.member;
    std::vector<double> window(x.begin() + static_cast<std::ptrdiff_t>(first), x.end());
    const auto f = std::find_if(of_mean.begin(), of_mean.end(), [&](const auto& q) { return q.first == c.member; });
    double value = 0.0;
    if (f != of_mean.end()) {
      Sym3 mean{};
      const std::size_t m = x.size() - first;
      for (std::size_t j = 0; j < 6; ++j)
        for (std::size_t k = first; k < x.size(); ++k) mean[j] += (ts.*comp[j])[k] / static_cast<double>(m);
      value = f->second(mean, i_factor);
      const double eps = 1e-6;
      for (std::size_t k = first; k < x.size(); ++k) {
        Sym3 y = mean;
        for (std::size_t j = 0; j < 6; ++j) y[j] += eps * ((ts.*comp[j])[k] - mean[j]);
        window[k - first] = value + (f->second(y, i_factor) - value) / eps;
      }
    }
    const BlockAverage ba = block_average(window);
    if (f == of_mean.end()) value = ba.mean;
    g.attr(c.name, value, c.unit);
    g.attr(std::string(c.name) + "_error", ba.se, c.unit);
    g.attr(std::string(c.name) + "_plateau", ba.plateau_found);
    if (c.member == &BoxSeries::mu_eff) mu_p.first = value;
    if (c.member == &BoxSeries::P) mu_p.second = value;
  }
  return mu_p;
}

/// What a shear-box run carries through its time loop and into its checkpoints.
template <class Law>
struct BoxState {
  std::optional<Engine<Law, LeesEdwards>> engine;
  BoxSeries ts;
  double wall_before = 0, cpu_before = 0;  ///< of earlier attempts (resumed runs) [s]
  double side = 0;                         ///< the box side at the start [m]
};

/// From the checkpoint (written with the fingerprint fp, else InputError).
template <class Law>
void resume_box(BoxState<Law>& s, const Law& law, const SceneParams& sp, const RunOptions& opts, const std::string& fp) {
  const auto ckpt = checkpoint_path(opts.out);
  h5::Reader r(ckpt);
  const auto& root = r.root();
  if (root.attr_string("fingerprint") != fp)
    throw InputError(fmt::format("checkpoint {} belongs to a run with other parameters; delete it to start afresh",
                                 ckpt.string()));
  const LeesEdwards box(read_box_state(root.open_group("box")));
  s.engine.emplace(law, io::read_state(root.open_group("state")), box, SmoothWalls{}, engine_settings(sp, Stage::Box));
  s.ts.read(root.open_group("timeseries"));
  s.wall_before = root.attr_real("wall_time");
  s.cpu_before = root.attr_real("cpu_time");
  s.side = root.attr_real("side_start");
  if (opts.progress) std::cerr << fmt::format("resuming {} at t = {:.6g} s\n", opts.out.string(), s.engine->time());
}

/// A fresh box (random start on the linear profile) and the time series' first row.
template <class Law>
void start_box(BoxState<Law>& s, const Law& law, const SceneParams& sp, const BoxParams& bp) {
  LeesEdwards box;
  Particles p = box_start(sp, bp, box);
  s.side = box.lx();
  validate_particles(p);
  s.engine.emplace(law, std::move(p), box, SmoothWalls{}, engine_settings(sp, Stage::Box));
  record_box_row(*s.engine, box_stress(*s.engine), sp, s.ts);
}

template <class Law>
void write_box_checkpoint(const BoxState<Law>& s, const std::filesystem::path& ckpt, const std::string& fp,
                          const LoopClock& clock) {
  const auto& e = *s.engine;
  h5::Writer w(ckpt);
  auto& root = w.root();
  root.attr("fingerprint", fp);
  root.attr("wall_time", clock.wall_total(), "s");
  root.attr("cpu_time", clock.cpu_total(), "s");
  root.attr("side_start", s.side, "m");
  auto bg = root.create_group("box");
  write_box_state(bg, e.periodicity().state());
  auto sg = root.create_group("state");
  io::write_state(sg, e.state());
  auto tg = root.create_group("timeseries");
  s.ts.write(tg);
  w.commit();
}

/// The run file (docs/shear-box.md); returns the steady means of mu_eff and P. wall, cpu: of
/// all attempts [s]; rate: particle-steps per second of this one.
template <class Law>
std::pair<double, double> write_box_run_file(const BoxState<Law>& s, const config::Config& cfg, const SceneParams& sp,
                                             const BoxParams& bp, const RunOptions& opts, double wall, double cpu,
                                             double rate) {
  const auto& e = *s.engine;
  h5::Writer w(opts.out);
  auto& root = w.root();
  write_run_attributes(root, cfg, "shear-box", wall, cpu, rate);
  auto pg = root.create_group("parameters");
  write_scene_keys(pg, cfg);
  pg.attr("d_p", sp.d_p, "m");
  pg.attr("rho", sp.rho, "kg/m^3");
  pg.attr("f_g", sp.scales().force(), "N");
  pg.attr("stress_unit", sp.scales().stress(), "Pa");
  pg.attr("f_max", sp.f_max(), "N");
  pg.attr("S_c", sp.rupture(), "m");
  pg.attr("dt", sp.dt, "s");
  pg.attr("t_col", sp.t_col, "s");
  pg.attr("dt_limit", sp.dt_limit, "s");
  pg.attr("n_free", static_cast<long long>(e.particles().size()), "1");
  pg.attr("pressure_set", bp.pressure, "Pa");
  pg.attr("shear_rate", bp.rate, "1/s");
  pg.attr("barostat_time", bp.tau_p, "s");
  pg.attr("box_lx", e.periodicity().lx(), "m");
  pg.attr("box_ly", e.periodicity().ly(), "m");
  pg.attr("box_side_start", s.side, "m");
  auto tg = root.create_group("timeseries");
  s.ts.write(tg);
  auto sg = root.create_group("steady");
  const auto mu_p = write_steady(sg, s.ts, bp, sp);
  auto fin = root.create_group("final");
  fin.attr("description", "particle state at the end of the run (SI; all free)");
  fin.attr("t", e.time(), "s");
  fin.attr("height", e.periodicity().lz(), "m");
  fin.attr("offset", e.periodicity().offset(), "m");
  io::write_particles(fin, e.particles());
  w.commit();
  return mu_p;
}

template <class Law>
RunStatus shear_box(const Law& law, const config::Config& cfg, const SceneParams& sp, const BoxParams& bp,
                    const RunOptions& opts) {
  const auto ckpt = checkpoint_path(opts.out);
  const std::string fp = fingerprint(cfg, [](const std::string& k) { return !may_change_on_resume(k); });
  BoxState<Law> s;
  if (opts.resume && std::filesystem::exists(ckpt)) resume_box(s, law, sp, opts, fp);
  else start_box(s, law, sp, bp);
  auto& e = *s.engine;
  start_compute();  // the inputs are read and checked; from here on a signal asks for a checkpoint
  LoopClock clock(opts, sp.checkpoint_wall, s.wall_before, s.cpu_before);
  // The sanity guard (docs/reliability.md): finite state, a box neither collapsed nor blown apart.
  auto guarded = [&] {
    const double ke = s.ts.kinetic_energy.back(), h = e.periodicity().lz();
    if (!std::isfinite(ke) || !std::isfinite(s.ts.P.back()) || !(h > 0.1 * s.side && h < 100.0 * s.side))
      throw UnphysicalState(fmt::format(
          "at t = {:.6g} s the shear box has height {:.4g} m (start {:.4g} m), pressure {:.4g} Pa, kinetic energy {:.4g} "
          "J: outside [0.1, 100] times the start or not finite; the time step or box.barostat_time is too small for "
          "these forces", e.time(), h, s.side, s.ts.P.back(), ke));
  };
  io::Progress progress(opts.out.filename().string(), opts.progress);
  const std::uint64_t start_steps = e.steps();
  while (e.steps() < bp.steps) {
    if (const int sig = stop_requested()) {
      write_box_checkpoint(s, ckpt, fp, clock);
      return report_stop(sig, opts, e.time(), e.steps(), bp.steps);
    }
    // The barostat reads the stress of every step, summed as the pairs are evaluated; the pair
    // results are kept for the time series' rows only.
    const bool row = (e.steps() + 1) % bp.every_ts == 0;
    ContactStress contact(e.particles(), e.periodicity());
    e.step(row, contact);
    const BoxStress st = box_stress(e, contact);
    const std::uint64_t k = e.steps();
    if (row) {
      record_box_row(e, st, sp, s.ts);
      guarded();
    }
    barostat_step(e, mean_pressure(st.total()), bp);
    if (clock.tick(k)) {
      if (clock.checkpoint_due()) write_box_checkpoint(s, ckpt, fp, clock);
      progress.update(static_cast<double>(k), static_cast<double>(bp.steps), e.time());
    }
  }
  const double wall = clock.wall(), cpu = clock.cpu();
  const double rate = static_cast<double>(e.steps() - start_steps) * static_cast<double>(e.particles().size()) /
                      std::max(wall, 1e-9);
  const auto [mu_mean, p_mean] = write_box_run_file(s, cfg, sp, bp, opts, s.wall_before + wall, s.cpu_before + cpu, rate);
  std::error_code ec;
  std::filesystem::remove(ckpt, ec);
  progress.finish(fmt::format("{} steps in {:.1f} s, steady mu_eff = {:.4g} at P = {:.4g} Pa; wrote {}", e.steps(), wall,
                              mu_mean, p_mean, opts.out.string()));
  return RunStatus::Complete;
}

}  // namespace

RunStatus run_shear_box(const config::Config& cfg, const RunOptions& opts) {
  const SceneParams sp = params_from(cfg);
  const BoxParams bp = box_params(cfg, sp);
  use_threads(sp.threads);
  return std::visit([&](const auto& law) { return shear_box(law, cfg, sp, bp, opts); }, sp.contact);
}

Plan plan_shear_box(const config::Config& cfg) {
  const SceneParams sp = params_from(cfg);
  const BoxParams bp = box_params(cfg, sp);
  Plan p;
  p.free = bp.n;
  p.steps = bp.steps;
  p.threads = sp.threads;
  p.checkpoint_interval = sp.checkpoint_wall;
  return p;
}

}  // namespace ws::dem::scene
