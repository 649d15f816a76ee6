// SPDX-License-Identifier: GPL-3.0-or-later
// Laws contract (E12 cohesion), E14 torque, measured density profile, run comparison.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "common/error.hpp"
#include "common/h5.hpp"
#include "continuum/prediction.hpp"
#include "continuum/run_comparison.hpp"

namespace wc = ws::continuum;

namespace {
const std::filesystem::path kData = std::filesystem::path(WS_SOURCE_DIR) / "tests/continuum/data";

wc::PredictionCase reference_case(double vb_nl, double gamma) {
  wc::PredictionCase in;
  in.geometry = {0.110, 0.0147, 0.085, 0.040};
  in.liquid = {vb_nl * ws::kNanolitre, gamma, 20.0 * std::numbers::pi / 180.0};
  return in;  // default Scales: docs/physics.md §3 particles
}
}  // namespace

TEST(Laws, FixtureIsReadAndCohesionFollowsE12) {
  const wc::Laws laws = wc::read_laws(kData / "laws.json");
  EXPECT_DOUBLE_EQ(laws.mu, 0.16);
  EXPECT_DOUBLE_EQ(laws.p, 2.5);
  EXPECT_DOUBLE_EQ(laws.c0_over_gamma, 1.2);
  EXPECT_DOUBLE_EQ(laws.solid_fraction, 0.58);
  // gamma = 0.020 N/m: gamma* = 0.020 / (f_g / d_p) = 0.40224 (§11: about 0.40);
  // V_b = 14 nl: S_c = (1 + theta/2) V_b^(1/3) = 1.17453 * 2.41014e-4 m = 2.83078e-4 m, S_c* = 0.128672.
  const auto c = wc::cohesion(laws, {14e-12, 0.020, 20.0 * std::numbers::pi / 180.0}, ws::Scales{});
  EXPECT_NEAR(c.gamma_star, 0.402242, 1e-6);
  EXPECT_NEAR(c.sc_star, 0.128672, 1e-6);
  EXPECT_NEAR(c.c_star, 0.402242 * (1.2 + 2.5 * 0.128672), 1e-5);
  EXPECT_NEAR(c.c, c.c_star * 22.6006, 1e-3);  // stress unit f_g / d_p^2 = 22.6 Pa (§11)
  // Dry and bridge-only-at-contact limits.
  EXPECT_EQ(wc::cohesion(laws, {14e-12, 0.0, 0.3}, ws::Scales{}).c, 0.0);
  EXPECT_NEAR(wc::cohesion(laws, {0.0, 0.020, 0.3}, ws::Scales{}).c_star, 1.2 * 0.402242, 1e-5);
}

TEST(Laws, MissingEntriesAreAllReported) {
  try {
    wc::parse_laws(nlohmann::json::parse(R"({"mu": {"value": 0.1}})"), "broken.json");
    FAIL();
  } catch (const ws::InputError& e) {
    EXPECT_GE(e.messages().size(), 8u);  // mu.stderr, p, c0/gamma, solid fraction, 5 scales
    EXPECT_NE(std::string(e.what()).find("/cohesion/p/value"), std::string::npos);
  }
}

TEST(Prediction, HydrostaticPressureAndE14Torque) {
  const wc::Laws laws = wc::read_laws(kData / "laws.json");
  const wc::Prediction p = wc::predict(laws, reference_case(14.0, 0.020));
  // rho_bulk = 0.58 * 2000 = 1160 kg/m^3, P(0) = rho_bulk g H = 455.184 Pa, P_avg = 227.592 Pa.
  EXPECT_NEAR(p.rho_bulk, 1160.0, 1e-9);
  EXPECT_NEAR(p.P_bottom, 455.184, 1e-9);
  EXPECT_NEAR(p.P_avg, 227.592, 1e-9);
  // E14: T = M (mu P_avg + c), M = 3.2086043e-3 m^3.
  EXPECT_NEAR(p.torque_e14, 3.2086043391385226e-3 * (0.16 * 227.592 + p.cohesion.c), 1e-12);
  ASSERT_TRUE(p.band.has_value()) << p.band_error;
  // E16 inverts E14: with the E14 torque it would return c itself.
  EXPECT_NEAR(p.torque_e14 / p.geometry_factor.M - laws.mu * p.P_avg, p.cohesion.c, 1e-9);
  // E16 on M's footing (net torque): the band's net torque is twice its surface torque.
  EXPECT_NEAR(p.band->net_torque(), 2.0 * p.band->torque, 1e-15);
  EXPECT_NEAR(p.c_eq_band, 2.0 * p.band->torque / p.geometry_factor.M - 0.16 * 227.592, 1e-9);
  // Like with like: the band model's net torque and E14's agree to a few per cent (E14 charges
  // the yield stress on every boundary, the band only on the shearing surface); comparing E14
  // with the surface torque alone would be 48 % off.
  const double rel = (p.band->net_torque() - p.torque_e14) / p.torque_e14;
  std::printf("band net torque %.5g N m, E14 %.5g N m: %+.2f %%\n", p.band->net_torque(), p.torque_e14, 100 * rel);
  EXPECT_LT(std::abs(rel), 0.08);
  EXPECT_GT(std::abs((p.band->torque - p.torque_e14) / p.torque_e14), 0.4);
  // Cohesion moves the band inward relative to the dry band (surface yield stress c > 0).
  const wc::Prediction dry = wc::predict(laws, reference_case(14.0, 0.0));
  ASSERT_TRUE(dry.band.has_value());
  EXPECT_LT(p.band->r_surface, dry.band->r_surface);
  EXPECT_GT(p.band->torque, dry.band->torque);
  const auto j = wc::to_json(p, laws);
  EXPECT_EQ(j["band"]["status"], "solved");
  EXPECT_EQ(j["pressure"]["P_avg"]["unit"], "Pa");
}

TEST(Prediction, MeasuredUniformDensityReproducesHydrostatic) {
  // Manufactured run file: uniform density 1160 kg/m^3 below H = 0.04 m, zero above.
  const std::filesystem::path file = std::filesystem::path(WS_BINARY_DIR) / "test_continuum_density.h5";
  const std::size_t nr = 5, nz = 61;
  std::vector<double> r(nr), z(nz), rho(nr * nz);
  for (std::size_t i = 0; i < nr; ++i) r[i] = 0.02 + 0.02 * i;
  for (std::size_t j = 0; j < nz; ++j) z[j] = 0.001 * j;
  for (std::size_t i = 0; i < nr; ++i)
    for (std::size_t j = 0; j < nz; ++j) rho[i * nz + j] = z[j] <= 0.040 + 1e-12 ? 1160.0 : 0.0;
  {
    ws::h5::Writer w(file);
    auto fields = w.root().create_group("fields");
    fields.write("r", r, "m");
    fields.write("z", z, "m");
    fields.write_nd("density", rho, {nr, nz}, "kg/m^3");
    w.commit();
  }
  const auto column = wc::read_density_column(file);
  const auto measured = wc::measured_yield_profile(column, 0.040, 9.81, 0.16, 5.0);
  // The trapezoid rule is exact for the linear P except in the grid cell above H, where the
  // density ramps from 1160 to 0: it adds dP = g 1160 (0.001 m) / 2 = 5.69 Pa everywhere.
  const double dP = 9.81 * 0.5 * 1160.0 * 0.001;
  const auto exact = wc::YieldProfile::tabulated({0.0, 0.040}, {dP, dP + 1160.0 * 9.81 * 0.040}, 0.16, 5.0);
  EXPECT_NEAR(measured.pressure(0.0), 1160.0 * 9.81 * 0.040 + dP, 1e-9);
  EXPECT_NEAR(measured.pressure(0.02), 1160.0 * 9.81 * 0.020 + dP, 1e-9);
  EXPECT_NEAR(measured.pressure(0.04), dP, 1e-9);
  const wc::CellGeometry g{0.110, 0.0147, 0.085, 0.040};
  const auto a = wc::solve_band(measured, g), b = wc::solve_band(exact, g);
  EXPECT_NEAR(a.r_surface, b.r_surface, 1e-9 * g.R_s);
  EXPECT_NEAR(a.torque, b.torque, 1e-8 * b.torque);
  std::filesystem::remove(file);
}

TEST(RunComparison, ReadsCalibrationOutputAndComparesSideBySide) {
  const wc::Laws laws = wc::read_laws(kData / "laws.json");
  const auto run = wc::parse_run_calibration(wc::read_json_file(kData / "run.calib.json"), "run.calib.json");
  EXPECT_NEAR(run.torque, 0.12, 1e-12);
  ASSERT_TRUE(run.band_centre.has_value());
  EXPECT_NEAR(*run.band_centre, 0.071, 1e-12);  // the highest fitted height (z = 0.036 m)
  EXPECT_NEAR(*run.band_centre_z, 0.036, 1e-12);
  EXPECT_NEAR(run.geometry.H, 0.039, 1e-15);  // the bed height, not the nominal 0.040
  EXPECT_NEAR(run.H_nominal, 0.040, 1e-15);
  ASSERT_TRUE(run.torque_outer.has_value());
  EXPECT_NEAR(*run.torque_outer, 0.0601, 1e-12);
  const auto j = wc::compare_with_run(laws, run);
  const double T_e14 = j["predicted"]["torque_E14"]["T"]["value"];
  const double T_band = j["predicted"]["band"]["torque"]["value"];
  const double T_band_net = j["predicted"]["band"]["torque_net"]["value"];
  EXPECT_NEAR(T_band_net, 2.0 * T_band, 1e-15);
  // Like with like: E14 and 2 T_band against the net torque, T_band against the outer torque.
  const auto& rel = j["relative_difference"];
  EXPECT_NEAR(rel["torque_net_E14"].get<double>(), (T_e14 - 0.12) / 0.12, 1e-12);
  EXPECT_NEAR(rel["torque_net_band"].get<double>(), (2.0 * T_band - 0.12) / 0.12, 1e-12);
  EXPECT_NEAR(rel["torque_outer_band"].get<double>(), (T_band - 0.0601) / 0.0601, 1e-12);
  EXPECT_NEAR(rel["torque_net_band"].get<double>(), rel["torque_outer_band"].get<double>(), 0.01);
  EXPECT_TRUE(rel.contains("band_centre"));
  EXPECT_LT(std::abs(rel["band_centre"].get<double>()), 0.1);
  // E16 with the measured torque and the run's band pressure, M at the bed height (E15).
  const double M39 = wc::geometry_factor({0.110, 0.0147, 0.085, 0.039}).M;
  EXPECT_NEAR(j["predicted"]["geometry_factor"]["M_m3"].get<double>(), M39, 1e-15);
  EXPECT_NEAR(j["c_eq_E16_from_measured_torque_Pa"].get<double>(), 0.12 / M39 - 0.16 * 230.0, 1e-6);
  EXPECT_NEAR(j["fill_height"]["H_nominal_m"].get<double>(), 0.040, 1e-15);
}

TEST(RunComparison, TheMeasuredDensityProfileSetsTheComparisonsPressure) {
  // predict --density-from: each comparison with --runs takes the measured profile (at the
  // run's bed height, 0.039 m), not the hydrostatic pressure of the laws' solid fraction.
  const wc::Laws laws = wc::read_laws(kData / "laws.json");
  const auto run = wc::parse_run_calibration(wc::read_json_file(kData / "run.calib.json"), "run.calib.json");
  wc::DensityColumn col;
  for (int j = 0; j < 45; ++j) {  // 700 kg/m^3 up to 0.039 m, nothing above
    col.z.push_back((j + 0.5) * 1e-3);
    col.rho.push_back(col.z.back() < 0.039 ? 700.0 : 0.0);
  }
  const auto hydro = wc::compare_with_run(laws, run);
  const auto meas = wc::compare_with_run(laws, run, {}, wc::MeasuredDensity{col, "ring.h5"});
  const double g = run.scales.g;
  const double expected = wc::measured_yield_profile(col, 0.039, g, laws.mu, 0.0).pressure_mean();
  const double P_meas = meas["predicted"]["pressure"]["P_avg"]["value"];
  const double P_hydro = hydro["predicted"]["pressure"]["P_avg"]["value"];
  EXPECT_NEAR(P_meas, expected, 1e-9 * expected);
  EXPECT_NEAR(P_meas, 700.0 * g * 0.039 / 2.0, 0.03 * P_meas) << "about rho g H_bed / 2";
  EXPECT_NEAR(P_hydro, laws.solid_fraction * run.scales.rho * g * 0.039 / 2.0, 1e-9 * P_hydro);
  EXPECT_EQ(meas["predicted"]["pressure"]["source"], "ring.h5");
  EXPECT_EQ(hydro["predicted"]["pressure"]["source"], "");
  // The lower pressure lowers the predicted band torque.
  const double T_meas = meas["predicted"]["band"]["torque_net"]["value"];
  const double T_hydro = hydro["predicted"]["band"]["torque_net"]["value"];
  EXPECT_LT(T_meas, T_hydro);
}

TEST(RunComparison, GeometricFactorFollowsTheRunsBedHeight) {
  const wc::Laws laws = wc::read_laws(kData / "laws.json");
  auto doc = wc::read_json_file(kData / "run.calib.json");
  const auto a = wc::compare_with_run(laws, wc::parse_run_calibration(doc, "a"));
  doc["geometry"]["H_bed_m"] = 0.036;
  const auto b = wc::compare_with_run(laws, wc::parse_run_calibration(doc, "b"));
  // E15: dM/dH = 2 pi (R_o^2 - R_i^2); the hydrostatic P_avg = rho_bulk g H / 2 follows H too.
  const double dMdH = 2.0 * std::numbers::pi * (0.110 * 0.110 - 0.0147 * 0.0147);
  const double Ma = a["predicted"]["geometry_factor"]["M_m3"], Mb = b["predicted"]["geometry_factor"]["M_m3"];
  EXPECT_NEAR(Ma - Mb, dMdH * 0.003, 1e-12);
  const double Pa = a["predicted"]["pressure"]["P_avg"]["value"], Pb = b["predicted"]["pressure"]["P_avg"]["value"];
  EXPECT_NEAR(Pa / Pb, 0.039 / 0.036, 1e-9);
}

TEST(Laws, SlightlyNegativeFittedCohesionIsZeroWithAWarningLargeNegativeIsAnError) {
  nlohmann::json doc = {{"mu", {{"value", 0.3}, {"stderr", 0.01}}},
                        {"cohesion", {{"p", {{"value", 0.5}, {"stderr", 0.2}}},
                                      {"c0_over_gamma", {{"value", -0.01}, {"stderr", 0.02}}}}},
                        {"density", {{"solid_fraction", {{"value", 0.6}}}}}};
  const ws::Scales sc{2.2e-3, 2000.0, 9.81};
  doc["scales"] = {{"d_p_m", sc.d_p}, {"rho_kg_m3", sc.rho}, {"g_m_s2", sc.g}, {"f_g_N", sc.force()},
                   {"stress_Pa", sc.stress()}};
  const auto laws = ws::continuum::parse_laws(doc, "laws.json");
  EXPECT_DOUBLE_EQ(laws.c0_over_gamma, -0.01);
  EXPECT_DOUBLE_EQ(laws.c0_over_gamma_stderr, 0.02);
  // V_b = 0: c* = gamma* (-0.01) = -0.004 +- 0.008 -> 0 with a warning.
  const auto zero = ws::continuum::cohesion(laws, {0.0, 0.02, 0.349}, sc);
  EXPECT_EQ(zero.c_star, 0.0);
  EXPECT_FALSE(zero.warning.empty());
  // V_b = 14 nl: positive, no warning; c* = gamma* (c0/gamma + p S_c*).
  const auto wet = ws::continuum::cohesion(laws, {14e-12, 0.02, 0.349}, sc);
  EXPECT_NEAR(wet.c_star, wet.gamma_star * (-0.01 + 0.5 * wet.sc_star), 1e-12);
  EXPECT_GT(wet.c_star, 0.0);
  EXPECT_TRUE(wet.warning.empty());
  // Far below zero: an error, not a number.
  doc["cohesion"]["c0_over_gamma"] = {{"value", -1.0}, {"stderr", 0.02}};
  EXPECT_THROW(ws::continuum::cohesion(ws::continuum::parse_laws(doc, "laws.json"), {0.0, 0.02, 0.349}, sc),
               ws::InputError);
}
