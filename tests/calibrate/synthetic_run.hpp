// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Test helper: DEM run files written with ws::h5::Writer exactly as
// docs/run-file.md describes, from known parameters plus noise.
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "common/h5.hpp"
#include "common/physics/scaling.hpp"
#include "dem/contact/adhesion.hpp"

namespace ws::calib::test {

inline std::filesystem::path temp_dir(const std::string& tag) {
  const auto d = std::filesystem::temp_directory_path() / ("ws_calib_" + tag + "_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

struct SyntheticRun {
  std::string model = "liquid";
  std::string equivalence;  ///< linear.equivalence attribute when non-empty
  std::string bridge_radius;  ///< liquid.radius attribute when non-empty ("reduced": E59, f_max halved)
  double gamma = 0.02, vb_nl = 14.0, theta_deg = 20.0, kc = 1.0;
  double R_o = 0.110, R_i = 0.0147, R_s = 0.085, H = 0.040, phi_deg = 30.0;
  double d_p = 2.2e-3, rho = 2000.0, f_rot = 0.01;
  double mu = 0.15, c_star = 0.5;  ///< yield law (E8) of the band
  double tau_noise_star = 0.02;    ///< Gaussian noise on tau* at every point
  double solid_fraction = 0.6;
  double torque_star = 5.0e4, torque_noise_star = 50.0, torque_ar = 0.8;  ///< AR(1) time series
  std::size_t nr = 96, nz = 20, n_t = 2048;
  double t_start = 80.0, dt_ts = 0.1;
  unsigned seed = 1;
  bool nan_in_tau = false;     ///< put a NaN into fields/tau
  bool constant_p = false;     ///< every P the same (degenerate yield fit)
  double H_bed = 0.039;        ///< settled bed height recorded by the packing [m]
  /// A bottom row inside the wall layer: solid fraction 0.3 phi, P and tau off the yield law
  /// (tau* = 3 mu P* + 4 c*), as the coarse-grained fields of the bottom row are.
  bool wall_layer = false;
  double torque_balance_star = 0.0;  ///< mean of torque_outer + torque_inner (0 in steady state)
  /// When finite: write fields/stress_rphi and stress_phiz whose shear sqrt(rphi^2 + phiz^2) follows
  /// tau* = shear_mu P* + shear_c (split 3:4 between the two components), unlike fields/tau.
  double shear_mu = std::numeric_limits<double>::quiet_NaN(), shear_c = 0.0;

  double band_reach = 0.5;  ///< the band centre moves in by this fraction of R_s - R_i at the top
  double band_centre(double z) const { return R_s - band_reach * (R_s - R_i) * (z / H) * (z / H); }
  double band_width(double z) const { return 3.0 * d_p * (1.0 + z / H); }
  std::vector<double> r_grid() const {
    std::vector<double> r(nr);
    for (std::size_t i = 0; i < nr; ++i) r[i] = R_i + (R_o - R_i) * static_cast<double>(i) / static_cast<double>(nr - 1);
    return r;
  }
  std::vector<double> z_grid() const {
    std::vector<double> z(nz);
    for (std::size_t k = 0; k < nz; ++k) z[k] = H * (static_cast<double>(k) + 0.5) / static_cast<double>(nz);
    return z;
  }
  Scales scales() const {
    Scales s;
    s.d_p = d_p;
    s.rho = rho;
    return s;
  }
};

/// The run file's /parameters of s.
inline void write_parameters(h5::Group& p, const SyntheticRun& s) {
  namespace law = ws::dem::law;
  const Scales sc = s.scales();
  const double theta = s.theta_deg * std::numbers::pi / 180.0, omega_rot = 2.0 * std::numbers::pi * s.f_rot;
  p.attr("contact.model", s.model);
  if (!s.equivalence.empty()) p.attr("linear.equivalence", s.equivalence);
  if (!s.bridge_radius.empty()) p.attr("liquid.radius", s.bridge_radius);
  p.attr("liquid.gamma", s.gamma, "N/m");
  p.attr("liquid.vb_nl", s.vb_nl, "nl");
  p.attr("liquid.theta_deg", s.theta_deg, "deg");
  p.attr("linear.kc", s.kc, "N/m");
  p.attr("d_p", s.d_p, "m");
  p.attr("rho", s.rho, "kg/m^3");
  p.attr("g", sc.g, "m/s^2");
  p.attr("f_g", sc.force(), "N");
  p.attr("R_o", s.R_o, "m");
  p.attr("R_i", s.R_i, "m");
  p.attr("R_s", s.R_s, "m");
  p.attr("H", s.H, "m");
  p.attr("Phi", s.phi_deg * std::numbers::pi / 180.0, "rad");
  p.attr("omega_rot", omega_rot, "rad/s");
  p.attr("bed_height", s.H_bed, "m");
  const double fmax = law::bridge_max_force(s.d_p, s.gamma, theta) * (s.bridge_radius == "reduced" ? 0.5 : 1.0);  // E3 (E59: half)
  p.attr("f_max", fmax, "N");
  p.attr("S_c", s.model == "linear" ? (std::isinf(s.kc) ? 0.0 : fmax / s.kc) : law::rupture_distance(s.vb_nl * kNanolitre, theta), "m");
}

/// The run file's /timeseries of s: the net torque an AR(1) series, draws from rng.
inline void write_timeseries(h5::Group& ts, const SyntheticRun& s, std::mt19937_64& rng,
                             std::normal_distribution<double>& N01) {
  const Scales sc = s.scales();
  std::vector<double> t(s.n_t), T(s.n_t), To(s.n_t), Ti(s.n_t);
  double e = 0.0;
  const double innov = s.torque_noise_star * std::sqrt(1.0 - s.torque_ar * s.torque_ar);
  for (std::size_t i = 0; i < s.n_t; ++i) {
    t[i] = s.t_start - 10.0 + s.dt_ts * static_cast<double>(i);
    e = s.torque_ar * e + innov * N01(rng);
    T[i] = (s.torque_star + e) * sc.torque();
    // E9: net = outer - inner; outer + inner = the balance (a fluctuation of its own).
    const double bal = (s.torque_balance_star + 0.5 * s.torque_noise_star * N01(rng)) * sc.torque();
    To[i] = 0.5 * (T[i] + bal);
    Ti[i] = 0.5 * (bal - T[i]);
  }
  ts.write("t", t, "s");
  ts.write("torque_net", T, "N m");
  ts.write("torque_outer", To, "N m");
  ts.write("torque_inner", Ti, "N m");
}

/// The run file's /fields of s: the erf band profile and the yield law with noise, draws from rng.
inline void write_fields(h5::Group& f, const SyntheticRun& s, std::mt19937_64& rng,
                         std::normal_distribution<double>& N01) {
  const Scales sc = s.scales();
  const double omega_rot = 2.0 * std::numbers::pi * s.f_rot;
  const auto r = s.r_grid(), z = s.z_grid();
  const std::size_t n = s.nr * s.nz;
  std::vector<double> om(n), vphi(n), gd(n), P(n), tau(n), phi(n, s.solid_fraction), s_rphi(n), s_phiz(n);
  for (std::size_t i = 0; i < s.nr; ++i)
    for (std::size_t k = 0; k < s.nz; ++k) {
      const std::size_t q = i * s.nz + k;
      const double W = s.band_width(z[k]), x = (r[i] - s.band_centre(z[k])) / W;
      om[q] = 0.5 * omega_rot * (1.0 + std::erf(x));  // Fenistein & van Hecke profile
      vphi[q] = om[q] * r[i];
      gd[q] = 0.5 * r[i] * omega_rot / (W * std::sqrt(std::numbers::pi)) * std::exp(-x * x);  // 1/2 r d omega/dr
      const double pstar = s.constant_p ? 8.0 : s.solid_fraction * s.rho * sc.g * (s.H - z[k]) / sc.stress();
      P[q] = pstar * sc.stress();
      tau[q] = (s.mu * pstar + s.c_star + s.tau_noise_star * N01(rng)) * sc.stress();
      const double shear = (s.shear_mu * pstar + s.shear_c) * sc.stress();
      s_rphi[q] = 0.6 * shear;
      s_phiz[q] = -0.8 * shear;
      if (s.wall_layer && k == 0) {
        phi[q] = 0.3 * s.solid_fraction;
        tau[q] = (3.0 * s.mu * pstar + 4.0 * s.c_star) * sc.stress();
      }
    }
  if (s.nan_in_tau) tau[n / 2] = std::numeric_limits<double>::quiet_NaN();
  f.write("r", r, "m");
  f.write("z", z, "m");
  const std::vector<std::size_t> dims{s.nr, s.nz};
  f.write_nd("omega", om, dims, "rad/s");
  f.write_nd("v_phi", vphi, dims, "m/s");
  f.write_nd("gammadot", gd, dims, "1/s");
  f.write_nd("P", P, dims, "Pa");
  f.write_nd("tau", tau, dims, "Pa");
  f.write_nd("solid_fraction", phi, dims, "1");
  if (std::isfinite(s.shear_mu)) {
    f.write_nd("stress_rphi", s_rphi, dims, "Pa");
    f.write_nd("stress_phiz", s_phiz, dims, "Pa");
  }
  f.attr("t_start", s.t_start, "s");
  f.attr("t_end", s.t_start + s.dt_ts * static_cast<double>(s.n_t), "s");
  f.attr("n_snapshots", 100LL);
  f.attr("kernel", "gaussian");
  f.attr("width", s.d_p, "m");
}

/// Write the run file; returns its path.
inline std::filesystem::path write_run(const std::filesystem::path& path, const SyntheticRun& s) {
  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> N01(0.0, 1.0);
  h5::Writer w(path);
  auto& root = w.root();
  root.attr("wetshear_version", "synthetic");
  root.attr("scene", "split-bottom");
  root.attr("seed", static_cast<long long>(s.seed));
  auto p = root.create_group("parameters");
  write_parameters(p, s);
  auto ts = root.create_group("timeseries");
  write_timeseries(ts, s, rng, N01);
  auto f = root.create_group("fields");
  write_fields(f, s, rng, N01);
  w.commit();
  return path;
}

}  // namespace ws::calib::test
