// SPDX-License-Identifier: GPL-3.0-or-later
// E8 from shear-box runs (calibrate/box_fit.*): the steady point read from a box run file in
// the stress unit, the weighted fit recovering a known mu and c*, the document `laws` reads,
// refusals (another scene, one pressure, points of different contact parameters).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <string>

#include "calibrate/box_fit.hpp"
#include "common/error.hpp"
#include "common/h5.hpp"

namespace fs = std::filesystem;
using namespace ws::calib;

namespace {
fs::path write_box_run(const fs::path& dir, const std::string& name, double unit, double p_star, double tau_star,
                       double se, const std::string& scene = "shear-box", double gamma = 0.0) {
  const fs::path f = dir / name;
  ws::h5::Writer w(f);
  auto& root = w.root();
  root.attr("scene", scene);
  auto par = root.create_group("parameters");
  const ws::Scales sc;  // the box records f_g, not g
  par.attr("stress_unit", unit, "Pa");
  par.attr("contact.model", gamma > 0.0 ? "liquid" : "dry");
  par.attr("d_p", sc.d_p, "m");
  par.attr("rho", sc.rho, "kg/m^3");
  par.attr("f_g", sc.force(), "N");
  par.attr("liquid.theta_deg", 20.0, "deg");
  par.attr("liquid.gamma", gamma, "N/m");
  par.attr("liquid.vb_nl", 0.0, "nl");
  par.attr("f_max", 2.0 * 3.14159 * 1.1e-3 * gamma, "N");
  par.attr("S_c", 0.0, "m");
  auto st = root.create_group("steady");
  st.attr("P", p_star * unit, "Pa");
  st.attr("P_error", 0.5 * se * unit, "Pa");
  st.attr("tau", tau_star * unit, "Pa");
  st.attr("tau_error", se * unit, "Pa");
  st.attr("inertial_number", 0.002, "1");
  st.attr("mu_eff", tau_star / p_star, "1");
  st.attr("mu_eff_error", se / p_star, "1");
  w.commit();
  return f;
}
}  // namespace

TEST(BoxFit, RecoversMuAndCohesionFromBoxPoints) {
  const fs::path dir = fs::temp_directory_path() / ("ws_boxfit_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const double unit = 22.6, mu = 0.31, c = 0.42;
  std::vector<BoxPoint> pts;
  const double ps[] = {4.0, 8.0, 12.0, 19.0};
  const double noise[] = {0.01, -0.01, 0.01, -0.01};  // +- one error: chi2 = 4 - fit's share
  for (int i = 0; i < 4; ++i)
    pts.push_back(read_box_point(write_box_run(dir, "p" + std::to_string(i) + ".h5", unit, ps[i],
                                               mu * ps[i] + c + noise[i], 0.01)));
  EXPECT_NEAR(pts[2].p_star, 12.0, 1e-12) << "read in the stress unit";
  EXPECT_NEAR(pts[2].tau_star_se, 0.01, 1e-12);
  EXPECT_EQ(pts[0].par.model, "dry");
  EXPECT_NEAR(pts[0].par.scales.g, ws::Scales{}.g, 1e-12) << "g from the box's force unit f_g";
  const BoxYield y = fit_box_yield(pts);
  EXPECT_NEAR(y.mu, mu, 3e-3);
  EXPECT_NEAR(y.c, c, 0.03);
  EXPECT_GT(y.mu_se, 0.0);
  EXPECT_GT(y.c_se, 0.0);
  EXPECT_LT(std::abs(y.c - c), 3 * y.c_se);
  const auto doc = box_document(y, dir / "fit.box.json");
  EXPECT_EQ(doc["schema"], "wetshear-calibrate/box/1");
  EXPECT_EQ(doc["points"].size(), 4u);
  EXPECT_EQ(doc["points"][0]["run"], "p0.h5") << "relative to the document's folder";
  EXPECT_EQ(doc["model"]["family"], "dry");
  EXPECT_NEAR(doc["scales"]["stress_Pa"].get<double>(), ws::Scales{}.stress(), 1e-9);
  EXPECT_NEAR(doc["yield"]["mu"]["value"].get<double>(), y.mu, 1e-15);
  EXPECT_NEAR(doc["yield"]["c_star"]["stderr"].get<double>(), y.c_se, 1e-15);
  EXPECT_NEAR(doc["yield"]["covariance"]["c_star_c_star"].get<double>(), y.c_se * y.c_se, 1e-12);
  EXPECT_LT(doc["yield"]["covariance"]["mu_c_star"].get<double>(), 0.0) << "points at P* > 0: mu and c* anti-correlated";
  EXPECT_EQ(doc["yield"]["residual"]["dof"], 2);
  // Points at one pressure, and a ring's run file, are refused.
  std::vector<BoxPoint> same(2, pts[0]);
  EXPECT_THROW(fit_box_yield(same), ws::InputError);
  EXPECT_THROW(read_box_point(write_box_run(dir, "ring.h5", unit, 1, 1, 0.1, "split-bottom")), ws::InputError);
  // A liquid point among dry ones: one box fit is one parameter point.
  std::vector<BoxPoint> mixed(pts.begin(), pts.begin() + 2);
  mixed.push_back(read_box_point(write_box_run(dir, "wet.h5", unit, 15, 5, 0.01, "shear-box", 0.02)));
  try {
    fit_box_yield(mixed);
    FAIL();
  } catch (const ws::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("one parameter point"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}
