// SPDX-License-Identifier: GPL-3.0-or-later
// The per-run analysis against the reference study's bookkeeping (issue 15): the torque
// of each wall group and their balance (E9), E15 at the measured bed height, and band
// points only inside the bulk (docs/physics.md §7.1).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "calibrate/macro_torque.hpp"
#include "calibrate/run_analysis.hpp"
#include "common/error.hpp"
#include "synthetic_run.hpp"

using namespace ws::calib;
namespace fs = std::filesystem;

namespace {

nlohmann::json analyse(const test::SyntheticRun& s, const std::string& tag, const RunOptions& opt = {}) {
  const fs::path f = test::write_run(test::temp_dir("analysis") / (tag + ".h5"), s);
  return analyse_run(read_run(f), opt);
}

}  // namespace

TEST(RunAnalysis, ReportsOuterInnerNetTorqueAndTheirBalance) {
  test::SyntheticRun s;
  s.torque_star = 6.0e4;
  const auto doc = analyse(s, "torques");
  const auto& T = doc["torque"];
  // E9: net = outer - inner; in steady state outer = -inner = net / 2.
  const double net = T["mean_star"], outer = T["outer"]["mean_star"], inner = T["inner"]["mean_star"];
  EXPECT_NEAR(net, 6.0e4, 3.0 * T["stderr_star"].get<double>());
  const double bal = T["balance"]["mean_star"], bal_se = T["balance"]["stderr_star"];
  EXPECT_NEAR(outer, 0.5 * (net + bal), 1e-9 * net);  // a factor 2 in the bookkeeping fails here
  EXPECT_NEAR(inner, 0.5 * (bal - net), 1e-9 * net);
  EXPECT_NEAR(outer - inner, net, 1e-9 * net);
  EXPECT_NEAR(outer, 0.5 * net, 4.0 * bal_se);
  EXPECT_GT(bal_se, 0.0);
  EXPECT_LT(std::abs(bal), 4.0 * bal_se) << "outer + inner must vanish within its error";
  // A run whose walls do not balance (a drift of 1 % of the net torque) is reported as such.
  s.torque_balance_star = 0.01 * s.torque_star;
  const auto drift = analyse(s, "drift")["torque"]["balance"];
  EXPECT_NEAR(drift["mean_star"].get<double>(), 600.0, 4.0 * drift["stderr_star"].get<double>());
  EXPECT_NEAR(drift["relative_to_outer"].get<double>(), 0.02, 0.004);
}

TEST(RunAnalysis, GeometricFactorUsesTheBedHeight) {
  test::SyntheticRun s;
  s.H_bed = 0.039;
  const auto a = analyse(s, "bed39")["geometry"];
  s.H_bed = 0.036;
  const auto b = analyse(s, "bed36")["geometry"];
  // E15: M = 2 pi H (R_o^2 - R_i^2) + (2/3) pi (R_o^3 + R_i^3 - 2 R_s^3); dM/dH = 2 pi (R_o^2 - R_i^2).
  const double dMdH = 2.0 * M_PI * (s.R_o * s.R_o - s.R_i * s.R_i);
  EXPECT_NEAR(a["M_m3"].get<double>(), geometry_factor({s.R_o, s.R_i, s.R_s, 0.039}).M, 1e-15);
  EXPECT_NEAR(a["M_m3"].get<double>() - b["M_m3"].get<double>(), dMdH * 0.003, 1e-12);
  EXPECT_NEAR(a["H_bed_m"].get<double>(), 0.039, 0.0);
  EXPECT_NEAR(a["H_m"].get<double>(), 0.040, 0.0);  // the nominal height is reported beside it
  EXPECT_NEAR(a["M_nominal_H_m3"].get<double>(), geometry_factor({s.R_o, s.R_i, s.R_s, 0.040}).M, 1e-15);
  EXPECT_GT(a["M_nominal_H_m3"].get<double>() - a["M_m3"].get<double>(), 0.5 * dMdH * 0.001);
}

TEST(RunAnalysis, BandPointsInsideTheWallLayerAreLeftOut) {
  test::SyntheticRun s;
  s.wall_layer = true;  // row z[0]: solid fraction 0.3 phi, tau far off the yield law
  s.tau_noise_star = 0.005;
  const auto doc = analyse(s, "wall");
  const auto& crit = doc["band"]["bulk_criterion"];
  ASSERT_EQ(crit["z_excluded_m"].size(), 1u);
  EXPECT_NEAR(crit["z_excluded_m"][0].get<double>(), s.z_grid()[0], 1e-15);
  EXPECT_NEAR(crit["solid_fraction_excluded"][0].get<double>(), 0.3 * s.solid_fraction, 1e-12);
  for (const auto& h : doc["band"]["heights"]) EXPECT_GT(h["z_m"].get<double>(), s.z_grid()[0]);
  // The yield law is the band's own: the wall row (tau* = 3 mu P* + 4 c*) would pull mu up.
  const double mu = doc["yield"]["mu"]["value"], mu_se = doc["yield"]["mu"]["stderr"];
  EXPECT_NEAR(mu, s.mu, 4.0 * mu_se + 1e-3);
  // P_avg is the mean over the bulk heights: the wall row has the largest pressure.
  const auto z = s.z_grid();
  double sum = 0.0;
  std::size_t n = 0;
  for (const auto& h : doc["band"]["heights"]) {
    const double zz = h["z_m"];
    const double pstar = s.solid_fraction * s.rho * 9.81 * (s.H - zz) / s.scales().stress();
    sum += pstar * h["n_points"].get<double>();
    n += h["n_points"].get<std::size_t>();
  }
  EXPECT_NEAR(doc["band"]["P_avg_star"].get<double>(), sum / static_cast<double>(n), 1e-9);
  // With the criterion switched off the wall row is back, and mu is off by far more than its error.
  RunOptions all;
  all.bulk_fraction = 0.0;
  const auto old = analyse(s, "wall_all", all);
  EXPECT_TRUE(old["band"]["bulk_criterion"]["z_excluded_m"].empty());
  EXPECT_GT(old["yield"]["mu"]["value"].get<double>() - s.mu, 10.0 * mu_se);
}

TEST(RunAnalysis, StressMeasureSqrtJ2OrTheShearComponents) {
  // fields/tau follows mu = 0.15, c* = 0.5; the shear components follow mu = 0.12, c* = 0.2:
  // each --stress choice recovers its own law, and the document says which it used.
  test::SyntheticRun s;
  s.tau_noise_star = 0.0;
  s.shear_mu = 0.12;
  s.shear_c = 0.2;
  const auto j2 = analyse(s, "stress_j2")["yield"];
  EXPECT_NEAR(j2["mu"]["value"].get<double>(), 0.15, 1e-9);
  EXPECT_NEAR(j2["c_star"]["value"].get<double>(), 0.5, 1e-8);
  EXPECT_EQ(j2["stress_measure"], "sqrt(J2)");
  RunOptions opt;
  opt.stress = RunOptions::Stress::shear;
  const auto sh = analyse(s, "stress_shear", opt)["yield"];
  EXPECT_NEAR(sh["mu"]["value"].get<double>(), 0.12, 1e-9);
  EXPECT_NEAR(sh["c_star"]["value"].get<double>(), 0.2, 1e-8);
  EXPECT_EQ(sh["stress_measure"], "sqrt(sigma_rphi^2 + sigma_phiz^2)");
  // a run file without the components cannot give the shear measure
  s.shear_mu = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(analyse(s, "stress_missing", opt), ws::InputError);
}

TEST(RunAnalysis, ReducedRadiusRunsAreAFamilyOfTheirOwn) {
  // E59 (liquid.radius = reduced) is an experiment: its runs never pool with E5's in the laws, and
  // their adhesive energy is E7 of E59's force (E5 at r / 2 with the run's halved f_max).
  test::SyntheticRun s;
  s.vb_nl = 75.0;
  const auto e5 = analyse(s, "e5")["model"];
  s.bridge_radius = "reduced";
  const auto e59 = analyse(s, "e59")["model"];
  EXPECT_EQ(e5["family"], "liquid");
  EXPECT_EQ(e59["family"], "liquid:reduced-radius");
  EXPECT_NEAR(e59["f_max_N"].get<double>(), 0.5 * e5["f_max_N"].get<double>(), 1e-18);
  const double d = s.d_p, vb = 75e-12, theta = s.theta_deg * M_PI / 180.0;
  const double f0 = e59["f_max_N"].get<double>();
  EXPECT_NEAR(e59["energy_J"].get<double>(), ws::physics::capillary_energy(0.25 * d, vb, theta, f0), 1e-22);
  EXPECT_LT(e59["energy_J"].get<double>(), e5["energy_J"].get<double>());
}
