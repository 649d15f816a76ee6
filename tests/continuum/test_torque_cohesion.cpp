// SPDX-License-Identifier: GPL-3.0-or-later
// Cohesion from the torque through the band model (E52, docs/physics.md): the inversion
// recovers a known cohesion, its sensitivities are the band's moments (envelope theorem),
// and its standard error matches the scatter of repeated noisy "measurements".
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "common/error.hpp"
#include "continuum/torque_cohesion.hpp"
#include "continuum/yield_profile.hpp"

namespace wc = ws::continuum;

namespace {

const wc::CellGeometry kCell{0.110, 0.0147, 0.085, 0.039};  // the reference cell at its bed height
constexpr double kRho = 1160.0, kG = 9.81, kMu = 0.16, kC = 10.0;

/// The band model's net torque 2 T_band for (mu, c): the synthetic "measurement".
double net_torque(double mu, double c, const wc::BandOptions& o = {}) {
  return wc::solve_band(wc::YieldProfile::hydrostatic(kRho, kG, kCell.H, mu, c), kCell, o).net_torque();
}

wc::TorqueCohesionInput input(double T, double mu, double T_se = 0.0, double mu_se = 0.0) {
  wc::TorqueCohesionInput in;
  in.geometry = kCell;
  in.rho_bulk = kRho;
  in.g = kG;
  in.mu = mu;
  in.mu_se = mu_se;
  in.torque_net = T;
  in.torque_se = T_se;
  return in;
}

}  // namespace

TEST(TorqueCohesion, RecoversTheCohesionOfABandModelMeasurement) {
  for (double c : {0.5, kC, 40.0}) {
    const double T = net_torque(kMu, c);
    const auto r = wc::invert_torque(input(T, kMu));
    std::printf("c = %g Pa: c_T = %.12g Pa after %d band solves\n", c, r.c, r.iterations);
    EXPECT_NEAR(r.c, c, 1e-6 * c);
    EXPECT_FALSE(r.extrapolated);
    EXPECT_LE(r.iterations, 8);
    EXPECT_LT(r.torque_dry, T);
  }
}

TEST(TorqueCohesion, SensitivitiesAreTheBandMoments) {
  // E52: dT/dc = 2 A and dT/dmu = 2 B at fixed P (envelope theorem), against central differences.
  const double T = net_torque(kMu, kC);
  const auto r = wc::invert_torque(input(T, kMu));
  const double h = 1e-3 * kC, hm = 1e-4;
  const double dTdc = (net_torque(kMu, kC + h) - net_torque(kMu, kC - h)) / (2 * h);
  const double dTdmu = (net_torque(kMu + hm, kC) - net_torque(kMu - hm, kC)) / (2 * hm);
  EXPECT_NEAR(1.0 / r.dc_dT, dTdc, 1e-5 * dTdc);
  EXPECT_NEAR(-r.dc_dmu / r.dc_dT, dTdmu, 1e-5 * dTdmu);
  // E14's footing: dT/dc is close to M (the band's area moment twice, against every boundary).
  EXPECT_GT(1.0 / r.dc_dT, 0.5 * wc::geometry_factor(kCell).M);
  EXPECT_LT(1.0 / r.dc_dT, 1.5 * wc::geometry_factor(kCell).M);
}

TEST(TorqueCohesion, StandardErrorMatchesTheScatterOfNoisyMeasurements) {
  wc::BandOptions fast;  // looser than the default, so that 200 inversions take seconds
  fast.rtol = 1e-8;
  fast.newton_tol = 1e-9;
  fast.n_scan = 16;
  const double T = net_torque(kMu, kC, fast);
  const double sigma_T = 0.014 * T, sigma_mu = 0.004;  // the quick preset's torque error and a run's mu error
  std::mt19937_64 rng(7);
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<double> c, se;
  for (int k = 0; k < 200; ++k) {
    const auto r = wc::invert_torque(input(T + sigma_T * N(rng), kMu + sigma_mu * N(rng), sigma_T, sigma_mu), fast);
    c.push_back(r.c);
    se.push_back(r.se);
  }
  double m = 0, s2 = 0, se_mean = 0;
  for (double v : c) m += v / c.size();
  for (double v : c) s2 += (v - m) * (v - m) / (c.size() - 1);
  for (double v : se) se_mean += v / se.size();
  const double scatter = std::sqrt(s2);
  std::printf("200 noisy inversions: mean c_T %.4g Pa (true %g), scatter %.4g Pa, mean stderr %.4g Pa, ratio %.3f\n", m,
              kC, scatter, se_mean, se_mean / scatter);
  EXPECT_NEAR(se_mean / scatter, 1.0, 0.15);
  EXPECT_NEAR(m, kC, 3.0 * scatter / std::sqrt(200.0));
}

TEST(TorqueCohesion, TorqueBelowTheCohesionlessBandIsExtrapolatedAndFlagged) {
  const double T0 = net_torque(kMu, 0.0);
  const auto r = wc::invert_torque(input(0.97 * T0, kMu));
  EXPECT_TRUE(r.extrapolated);
  EXPECT_LT(r.c, 0.0);
  EXPECT_NEAR(r.c, -0.03 * T0 * r.dc_dT, 1e-9 * T0 * r.dc_dT);
  EXPECT_NEAR(r.torque_dry, T0, 1e-12 * T0);
}

TEST(TorqueCohesion, BadInputIsRefused) {
  EXPECT_THROW(wc::invert_torque(input(-1.0, kMu)), ws::InputError);
  EXPECT_THROW(wc::invert_torque(input(0.1, 0.0)), ws::InputError);
  auto in = input(0.1, kMu);
  in.rho_bulk = std::nan("");
  EXPECT_THROW(wc::invert_torque(in), ws::InputError);
}

namespace {

/// The fields of a `wetshear-calibrate run` document that add_torque_cohesion reads.
nlohmann::json calib_doc(double torque_net, double mu) {
  return {{"schema", "wetshear-calibrate/run/1"},
          {"geometry", {{"R_o_m", kCell.R_o}, {"R_i_m", kCell.R_i}, {"R_s_m", kCell.R_s}, {"H_bed_m", kCell.H}}},
          {"solid_fraction", {{"value", 0.58}}},
          {"scales", {{"rho_kg_m3", kRho / 0.58}, {"g_m_s2", kG}, {"stress_Pa", 22.6}}},
          {"yield", {{"mu", {{"value", mu}, {"stderr", 0.002}}}, {"c_star", {{"value", 0.5}, {"stderr", 0.05}}}}},
          {"torque", {{"mean_N_m", torque_net}, {"stderr_N_m", 0.001}}}};
}

}  // namespace

TEST(TorqueCohesion, NoBandSurfaceIsRecordedNotThrown) {
  // A torque the band model reaches with a moderate cohesion is solved; at a flat yield law
  // (mu -> 0, as E8 gives at gamma = 1 N/m) with a large torque the minimum-torque surface closes
  // below the free surface: c_T is not defined, and the section says so instead of failing the run.
  const auto solved = wc::add_torque_cohesion(calib_doc(net_torque(kMu, kC), kMu), "ok.calib.json");
  EXPECT_EQ(solved["torque_cohesion"]["status"], "solved");
  EXPECT_NEAR(solved["torque_cohesion"]["c_T_Pa"]["value"].get<double>(), kC, 1e-6 * kC);
  const auto none = wc::add_torque_cohesion(calib_doc(0.46, 0.0054), "flat.calib.json");
  const auto& tc = none["torque_cohesion"];
  EXPECT_EQ(tc["status"], "no band solution");
  EXPECT_TRUE(tc["c_T_star"]["value"].is_null());
  EXPECT_NE(tc["warning"].get<std::string>().find("no stationary band surface"), std::string::npos) << tc.dump();
  EXPECT_FALSE(tc.contains("compare"));
  EXPECT_EQ(none["yield"], calib_doc(0.46, 0.0054)["yield"]);  // the rest of the document as it was
}
