// SPDX-License-Identifier: GPL-3.0-or-later
// E8 from shear-box runs (calibrate/box_fit.*): the steady point read from a box run file in
// the stress unit, the weighted fit recovering a known mu and c*, refusals.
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
                       double se, const std::string& scene = "shear-box") {
  const fs::path f = dir / name;
  ws::h5::Writer w(f);
  auto& root = w.root();
  root.attr("scene", scene);
  auto par = root.create_group("parameters");
  par.attr("stress_unit", unit, "Pa");
  par.attr("contact.model", "dry");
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
  EXPECT_EQ(pts[0].model, "dry");
  const BoxYield y = fit_box_yield(pts);
  EXPECT_NEAR(y.mu, mu, 3e-3);
  EXPECT_NEAR(y.c, c, 0.03);
  EXPECT_GT(y.mu_se, 0.0);
  EXPECT_GT(y.c_se, 0.0);
  EXPECT_LT(std::abs(y.c - c), 3 * y.c_se);
  EXPECT_EQ(to_json(y)["points"].size(), 4u);
  // Points at one pressure, and a ring's run file, are refused.
  std::vector<BoxPoint> same(2, pts[0]);
  EXPECT_THROW(fit_box_yield(same), ws::InputError);
  EXPECT_THROW(read_box_point(write_box_run(dir, "ring.h5", unit, 1, 1, 0.1, "split-bottom")), ws::InputError);
  fs::remove_all(dir);
}
