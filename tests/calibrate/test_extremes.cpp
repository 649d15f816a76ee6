// SPDX-License-Identifier: GPL-3.0-or-later
// Calibration on extreme inputs (issue 9): c* near 0, c* >> mu P*, and a band that reaches
// the inner wall give a result or a clear error, never a silent NaN.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "calibrate/run_analysis.hpp"
#include "calibrate/run_file.hpp"
#include "synthetic_run.hpp"

namespace {

using ws::calib::test::SyntheticRun;

nlohmann::json analyse(const SyntheticRun& s, const std::string& tag) {
  const auto path = ws::calib::test::temp_dir("extremes") / (tag + ".h5");
  ws::calib::test::write_run(path, s);
  return ws::calib::analyse_run(ws::calib::read_run(path));
}

/// Every number in the document is finite (NaN would be written as null by nlohmann); the one
/// documented null is an infinite k_c (`kc_infinite`: no adhesion).
void expect_no_nan(const nlohmann::json& j, const std::string& where = "") {
  if (j.is_number()) {
    EXPECT_TRUE(std::isfinite(j.get<double>())) << where;
  } else if (j.is_null()) {
    ADD_FAILURE() << "null (NaN) at " << where;
  } else if (j.is_object()) {
    for (const auto& [k, v] : j.items())  // JSON has no inf: an infinite k_c is null, flagged beside it
      if (!(k == "kc_N_m" && v.is_null() && j.value("kc_infinite", false))) expect_no_nan(v, where + "/" + k);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) expect_no_nan(j[i], where + "/" + std::to_string(i));
  }
}

}  // namespace

TEST(CalibrationExtremes, CohesionNearZeroIsFittedAsZeroWithinItsError) {
  SyntheticRun s;
  s.c_star = 0.0;
  const auto j = analyse(s, "c0");
  expect_no_nan(j);
  const double c = j["yield"]["c_star"]["value"], c_se = j["yield"]["c_star"]["stderr"];
  const double mu = j["yield"]["mu"]["value"], mu_se = j["yield"]["mu"]["stderr"];
  EXPECT_GT(c_se, 0.0);
  EXPECT_LT(std::abs(c), 3 * c_se);
  EXPECT_LT(c_se, 0.05);  // resolves 0 to better than 0.05 (c* of the default bridge ~ 0.1-0.5)
  EXPECT_NEAR(mu, s.mu, 3 * mu_se);
}

TEST(CalibrationExtremes, CohesionFarAboveFrictionalStressIsRecovered) {
  SyntheticRun s;
  s.c_star = 50.0;  // mu P* <= 0.15 * 15 ~ 2.3 in this cell
  const auto j = analyse(s, "c50");
  expect_no_nan(j);
  const double c = j["yield"]["c_star"]["value"], c_se = j["yield"]["c_star"]["stderr"];
  EXPECT_NEAR(c, 50.0, 3 * c_se);
  EXPECT_NEAR(c, 50.0, 0.5);  // a factor of two or a sign error would be far outside
  EXPECT_NEAR(j["yield"]["mu"]["value"].get<double>(), s.mu, 3 * j["yield"]["mu"]["stderr"].get<double>());
}

TEST(CalibrationExtremes, BandReachingTheInnerWallGivesFitsOrReasonsNotNaN) {
  for (double reach : {1.0, 1.3}) {  // top of the band at R_i, and beyond it (outside the cell)
    SyntheticRun s;
    s.band_reach = reach;
    const auto j = analyse(s, "reach" + std::to_string(reach));
    expect_no_nan(j, "reach " + std::to_string(reach));
    int fitted = 0, refused = 0;
    for (const auto& h : j["band"]["heights"]) {
      if (h["erf"]["fitted"].get<bool>()) {
        ++fitted;
        const double rc = h["erf"]["centre_m"]["value"];
        EXPECT_GE(rc, s.R_i - 1e-12);
        EXPECT_LE(rc, s.R_o + 1e-12);
      } else {
        ++refused;
        EXPECT_FALSE(h["erf"]["reason"].get<std::string>().empty());
      }
    }
    EXPECT_GT(fitted, 5) << "the lower heights are inside the cell";
    if (reach > 1.0) {
      EXPECT_GT(refused, 0) << "heights whose centre lies inside the inner wall have a reason";
    }
    EXPECT_NEAR(j["yield"]["mu"]["value"].get<double>(), s.mu, 3 * j["yield"]["mu"]["stderr"].get<double>());
  }
}
