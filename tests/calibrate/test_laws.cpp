// SPDX-License-Identifier: GPL-3.0-or-later
// Across-run laws (docs/physics.md §7.2) on synthetic per-run results from known parameters plus noise.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <numbers>
#include <random>

#include "calibrate/laws.hpp"
#include "calibrate/macro_torque.hpp"
#include "common/error.hpp"
#include "dem/contact/adhesion.hpp"
#include "stats.hpp"

using namespace ws::calib;
using nlohmann::json;

namespace {

const double kTheta = 20.0 * std::numbers::pi / 180.0;
const std::vector<double> kGammas{0.01, 0.02, 0.04, 0.06, 0.10};
const std::vector<double> kVolumes{0, 1, 2, 4.2, 8, 14, 20, 75, 140, 200};

struct Truth {
  double mu = 0.16, c0g = 1.0, p = 3.0, p_avg = 8.0;
  double u = 4.0, v = 1.1;  ///< energy data set: c* = v gamma* + u E*
};

double m_star() {
  const ws::Scales sc;
  return geometry_factor({0.110, 0.0147, 0.085, 0.040}).M / std::pow(sc.d_p, 3);
}

std::string key(double v) { return fmt::format("{:.6g}", v); }

/// One sweep of liquid runs; energy = true draws c* from the energy law instead of E12.
std::vector<RunSummary> sweep(unsigned seed, double sigma_c, bool energy = false, const Truth& t = {}) {
  const ws::Scales sc;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N(0.0, 1.0);
  const double sigma_mu = 0.01, M = m_star(), sigma_T = sigma_c * M;
  std::vector<RunSummary> out;
  for (double g : kGammas)
    for (double vb : kVolumes) {
      RunSummary r;
      r.source = fmt::format("g{}_v{}", g, vb);
      r.family = "liquid";
      r.gamma = g;
      r.gamma_star = g / sc.surface_tension();
      r.vb_nl = vb;
      r.sc_star = ws::dem::law::rupture_distance(vb * ws::kNanolitre, kTheta) / sc.d_p;
      r.f_max = ws::dem::law::bridge_max_force(sc.d_p, g, kTheta);
      r.energy_star = ws::dem::law::capillary_energy(0.5 * sc.d_p, vb * ws::kNanolitre, kTheta, r.f_max) / sc.energy();
      const double c = energy ? t.v * r.gamma_star + t.u * r.energy_star : r.gamma_star * (t.c0g + t.p * r.sc_star);
      r.c = c + sigma_c * N(rng);
      r.c_se = sigma_c;
      r.mu = t.mu + sigma_mu * N(rng);
      r.mu_se = sigma_mu;
      r.p_avg = t.p_avg;
      r.torque = macro_torque(M, t.mu, t.p_avg, c) + sigma_T * N(rng);  // E14
      r.torque_se = sigma_T;
      r.solid_fraction = 0.6;
      r.geometry = {0.110, 0.0147, 0.085, 0.040, std::numbers::pi / 6};
      r.H_bed = 0.040;
      r.M_star = M;
      out.push_back(r);
    }
  return out;
}

struct Check {
  std::string pointer;  ///< to a {"value", "stderr"} object
  double truth;
};

std::vector<Check> checks(bool energy, const Truth& t = {}) {
  const ws::Scales sc;
  std::vector<Check> c;
  const std::string L = "/families/liquid";
  if (energy) {
    for (double g : kGammas) {
      c.push_back({L + "/energy/c_vs_E/gamma=" + key(g) + "/parameters/q", t.u});
      c.push_back({L + "/energy/c_vs_E/gamma=" + key(g) + "/parameters/r", t.v * g / sc.surface_tension()});
    }
    c.push_back({L + "/energy/scaling_line/parameters/u", t.u});
    c.push_back({L + "/energy/scaling_line/parameters/v", t.v});
    c.push_back({L + "/energy/scaling_power/parameters/beta", 1.0});
    c.push_back({L + "/energy/scaling_power/parameters/lnA", std::log(t.u)});
    return c;
  }
  c.push_back({"/mu", t.mu});
  c.push_back({"/cohesion/p", t.p});
  c.push_back({"/cohesion/c0_over_gamma", t.c0g});
  c.push_back({L + "/E18/parameters/g", t.p});
  c.push_back({L + "/E18/parameters/h", 0.0});
  c.push_back({L + "/E17", t.p});
  const double M = m_star();
  for (double g : kGammas) {
    const double gs = g / sc.surface_tension();
    c.push_back({L + "/c0/gamma=" + key(g), t.c0g * gs});
    c.push_back({L + "/E10/gamma=" + key(g), gs * t.p});
  }
  for (double vb : {0.0, 4.2, 200.0}) {
    const double s = ws::dem::law::rupture_distance(vb * ws::kNanolitre, kTheta) / sc.d_p;
    c.push_back({L + "/E11/S_c_star=" + key(s) + "/parameters/alpha", 1.0});
    c.push_back({L + "/E11/S_c_star=" + key(s) + "/parameters/k", std::log(t.c0g + t.p * s)});
    c.push_back({L + "/E13/S_c_star=" + key(s) + "/parameters/l", M * (t.c0g + t.p * s)});
    c.push_back({L + "/E13/S_c_star=" + key(s) + "/parameters/t", M * t.mu * t.p_avg});
  }
  return c;
}

/// The recovery tests fit every law to every run (no selection).
LawsOptions all_runs(bool allow_partial = false) { return {.allow_partial = allow_partial, .selection = Selection::everything()}; }

std::pair<double, double> estimate(const json& doc, const std::string& pointer) {
  const json& j = doc.at(json::json_pointer(pointer));
  return {j.at("value").get<double>(), j.at("stderr").get<double>()};
}

}  // namespace

TEST(Laws, RecoverKnownParametersWithinThreeStderr) {
  for (bool energy : {false, true})
    for (const auto& [seed, noise] : std::vector<std::pair<unsigned, double>>{{1, 0.002}, {3, 0.002}, {3, 0.05}, {4, 0.05}}) {
      const json doc = fit_laws(sweep(seed, noise, energy), all_runs());
      for (const auto& c : checks(energy)) {
        const auto [v, se] = estimate(doc, c.pointer);
        EXPECT_NEAR(v, c.truth, 3.0 * se) << c.pointer << " seed " << seed << " noise " << noise;
        EXPECT_GT(se, 0.0) << c.pointer;
        // at low noise also a tight absolute bound: a factor of two or a sign cannot hide behind a stderr
        if (noise < 0.01) {
          EXPECT_NEAR(v, c.truth, 0.03 * std::abs(c.truth) + 0.01) << c.pointer;
        }
      }
      EXPECT_EQ(doc["cohesion"]["p"]["n_points"].get<int>(), 45);  // 5 gammas x 9 wet volumes
      EXPECT_NEAR(doc["density"]["solid_fraction"]["value"].get<double>(), 0.6, 1e-12);
    }
}

TEST(Laws, StderrMatchesScatterOverSeeds) {
  for (bool energy : {false, true})
    for (double noise : {0.002, 0.05}) {
      std::map<std::string, std::vector<double>> est, se;
      std::size_t beyond3 = 0, total = 0;
      for (unsigned seed = 100; seed < 260; ++seed) {
        const json doc = fit_laws(sweep(seed, noise, energy), all_runs());
        for (const auto& c : checks(energy)) {
          const auto [v, s] = estimate(doc, c.pointer);
          est[c.pointer].push_back(v);
          se[c.pointer].push_back(s);
          beyond3 += std::abs(v - c.truth) > 3.0 * s ? 1 : 0;
          ++total;
        }
      }
      for (const auto& c : checks(energy)) {
        const double ratio = test::stats(se[c.pointer]).mean / test::stats(est[c.pointer]).sd;
        std::printf("laws, noise %g: %-55s stderr/scatter %.3f\n", noise, c.pointer.c_str(), ratio);
        EXPECT_NEAR(ratio, 1.0, 0.3) << c.pointer << " noise " << noise;
      }
      // Gaussian: 0.27 % beyond 3 sigma
      std::printf("laws, noise %g: %zu of %zu estimates beyond 3 stderr\n", noise, beyond3, total);
      EXPECT_LT(static_cast<double>(beyond3), 0.01 * static_cast<double>(total));
    }
}

TEST(Laws, DifferentGeometryIsAnError) {
  auto runs = sweep(1, 0.01);
  runs[7].geometry.H = 0.03;
  try {
    fit_laws(runs);
    FAIL();
  } catch (const ws::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("different geometry"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(runs[7].source), std::string::npos);
  }
}

TEST(Laws, MissingZeroVolumeRunIsAnErrorUnlessPartial) {
  auto runs = sweep(1, 0.01);
  std::erase_if(runs, [](const RunSummary& r) { return r.gamma == 0.04 && r.vb_nl == 0.0; });
  try {
    fit_laws(runs, all_runs());
    FAIL();
  } catch (const ws::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no V_b = 0"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("0.04"), std::string::npos) << e.what();
  }
  const json doc = fit_laws(runs, all_runs(true));
  EXPECT_EQ(doc["families"]["liquid"]["c0"]["gamma=0.04"]["status"], "not fitted");
  EXPECT_EQ(doc["families"]["liquid"]["E10"]["gamma=0.04"]["status"], "not fitted");
  EXPECT_FALSE(doc["families"]["liquid"]["E10"]["gamma=0.04"].contains("value"));
  EXPECT_EQ(doc["families"]["liquid"]["E10"]["gamma=0.02"]["status"], "fitted");
  EXPECT_EQ(doc["cohesion"]["p"]["n_points"].get<int>(), 36);  // the 0.04 runs left out
}

TEST(Laws, DegenerateLawIsReportedNotNumbered) {
  const auto keep = [](std::vector<std::pair<double, double>> which) {
    auto runs = sweep(1, 0.01);
    std::erase_if(runs, [&](const RunSummary& r) {
      for (const auto& [g, v] : which)
        if (r.gamma == g && r.vb_nl == v) return false;
      return true;
    });
    return runs;
  };
  const std::string s14 = "S_c_star=" + key(ws::dem::law::rupture_distance(14e-12, kTheta) / 2.2e-3);
  {
    // two gammas, one wet volume: E18 (a line in S_c*) sees a single x -> degenerate
    const json doc = fit_laws(keep({{0.02, 0}, {0.04, 0}, {0.02, 14}, {0.04, 14}}), all_runs());
    const json& e18 = doc["families"]["liquid"]["E18"];
    EXPECT_EQ(e18["status"], "error");
    EXPECT_NE(e18["reason"].get<std::string>().find("degenerate x"), std::string::npos) << e18["reason"];
    EXPECT_FALSE(e18.contains("parameters"));
    EXPECT_EQ(doc["families"]["liquid"]["E11"][s14]["status"], "fitted");  // 2 points, 2 parameters
  }
  {
    // one gamma, one wet volume: E11 at that volume has one point for two parameters
    const json doc = fit_laws(keep({{0.02, 0}, {0.02, 14}}), all_runs());
    const json& e11 = doc["families"]["liquid"]["E11"][s14];
    EXPECT_EQ(e11["status"], "error");
    EXPECT_NE(e11["reason"].get<std::string>().find("fewer points than parameters"), std::string::npos);
    EXPECT_EQ(doc["families"]["liquid"]["E18"]["status"], "error");
    // E12 with one point: no degrees of freedom, the point's own (absolute) errors are propagated
    const json& p = doc["cohesion"]["p"];
    EXPECT_EQ(p["status"], "fitted");
    EXPECT_EQ(p["n_points"], 1);
    const double gs = 0.02 / ws::Scales{}.surface_tension(), sc = ws::dem::law::rupture_distance(14e-12, kTheta) / 2.2e-3;
    EXPECT_NEAR(p["stderr"].get<double>(), std::sqrt(2.0) * 0.01 / gs / sc, 1e-9);  // c* and c0* errors, 0.01 each
  }
}

TEST(Laws, FamiliesAreFittedApart) {
  auto runs = sweep(5, 0.002);
  // linear runs (equal-energy equivalence) with twice the cohesion slope, and dry runs
  auto lin = sweep(6, 0.002, false, Truth{.p = 6.0});
  for (auto& r : lin) r.family = "linear:energy";
  runs.insert(runs.end(), lin.begin(), lin.end());
  for (unsigned k = 0; k < 3; ++k) {
    RunSummary d = runs.front();
    d.source = "dry" + std::to_string(k);
    d.family = "liquid";  // gamma = 0 makes it dry whatever the model says
    d.gamma = d.gamma_star = d.sc_star = d.energy_star = 0.0;
    d.c = 0.01 * k;
    runs.push_back(d);
  }
  const json doc = fit_laws(runs, all_runs());
  const auto& f = doc["families"];
  EXPECT_TRUE(f.contains("liquid") && f.contains("linear:energy") && f.contains("dry"));
  EXPECT_NEAR(f["liquid"]["E12"]["value"].get<double>(), 3.0, 0.05);
  EXPECT_NEAR(f["linear:energy"]["E12"]["value"].get<double>(), 6.0, 0.1);
  EXPECT_NEAR(doc["cohesion"]["p"]["value"].get<double>(), 3.0, 0.05);  // the contract is the liquid family
  EXPECT_NEAR(f["dry"]["c_star"]["value"].get<double>(), 0.01, 0.005);
  EXPECT_FALSE(f["dry"].contains("E12"));
  // mu over all points of all families: the three dry runs are replicas of one point (E53)
  EXPECT_EQ(doc["mu"]["n_points"].get<int>(), 101);
  EXPECT_EQ(doc["replicas"]["points"][0]["n"].get<int>(), 3);
  EXPECT_EQ(f["liquid"]["mu"]["n_points"].get<int>(), 50);
}

TEST(Selection, StudyDefaultsChooseTheRunsOfEachLaw) {
  auto runs = sweep(7, 0.002);  // gamma 0.01 ... 0.10, V_b 0 ... 200
  RunSummary d = runs.front();   // the dry run: gamma* = 0 point of E13
  d.source = "dry";
  d.family = "dry";
  d.gamma = d.gamma_star = d.sc_star = d.energy_star = d.vb_nl = 0.0;
  d.c = 0.0;
  d.torque = 1234.5;
  runs.push_back(d);
  const json doc = fit_laws(runs);  // the reference study's selection
  const auto& L = doc["families"]["liquid"];
  // mu for the continuum: 0.02 <= gamma <= 0.04 only (2 gammas x 10 volumes).
  EXPECT_EQ(doc["mu"]["n_points"].get<int>(), 20);
  EXPECT_EQ(doc["mu"]["left_out"].size(), 31u);  // 0.01, 0.06, 0.10 and the dry run
  EXPECT_EQ(doc["mu_by_run"].size(), runs.size());
  // E11 where c* is linear in gamma: gamma <= 0.04 (3 of 5 surface tensions).
  const std::string s14 = "S_c_star=" + key(ws::dem::law::rupture_distance(14e-12, kTheta) / 2.2e-3);
  const auto& e11 = L["E11"][s14];
  EXPECT_EQ(e11["n_points"].get<int>(), 3);
  ASSERT_EQ(e11["left_out"].size(), 2u);
  EXPECT_NE(e11["left_out"][0]["reason"].get<std::string>().find("gamma = 0.06 N/m not in [0, 0.04] N/m"),
            std::string::npos)
      << e11["left_out"][0]["reason"];
  EXPECT_EQ(e11["left_out_data"]["x"].size(), 2u);
  // E13 includes the dry run as gamma* = 0: t is its torque, not an extrapolation.
  const auto& e13 = L["E13"][s14];
  EXPECT_EQ(e13["n_points"].get<int>(), 5);  // dry, 0.01, 0.02, 0.04, 0.06
  EXPECT_EQ(e13["data"]["x"][0].get<double>(), 0.0);
  EXPECT_EQ(e13["runs"][0], "dry");
  // E18 at gamma = 0.02 only: 9 wet volumes.
  EXPECT_EQ(L["E18"]["n_points"].get<int>(), 9);
  // Its parameter covariance: the diagonal is the squared standard errors, the slope and the
  // intercept anti-correlated (all S_c* > 0).
  const auto& cov = L["E18"]["covariance"];
  ASSERT_EQ(cov["parameters"], json({"g", "h"}));
  const double sg = L["E18"]["parameters"]["g"]["stderr"], sh = L["E18"]["parameters"]["h"]["stderr"];
  EXPECT_NEAR(cov["matrix"][0][0].get<double>(), sg * sg, 1e-9 * sg * sg);
  EXPECT_NEAR(cov["matrix"][1][1].get<double>(), sh * sh, 1e-9 * sh * sh);
  EXPECT_LT(cov["correlation"][0][1].get<double>(), -0.3);
  EXPECT_NEAR(cov["correlation"][0][1].get<double>(), cov["correlation"][1][0].get<double>(), 1e-12);
  // E12: gamma <= 0.04 and V_b <= 200 (all volumes here): 3 gammas x 9.
  EXPECT_EQ(doc["cohesion"]["p"]["n_points"].get<int>(), 27);
  EXPECT_NEAR(doc["cohesion"]["p"]["value"].get<double>(), 3.0, 0.05);
  EXPECT_EQ(doc["selection"]["source"], "defaults of the reference study");
  // E11 at a V_b whose every surface tension is outside the selection: not selected, not an error.
  auto high = runs;
  std::erase_if(high, [](const RunSummary& r) { return r.gamma > 0.0 && r.gamma < 0.06 && r.vb_nl == 14.0; });
  const json h = fit_laws(high, {.allow_partial = true});
  EXPECT_EQ(h["families"]["liquid"]["E11"][s14]["status"], "not selected");
  EXPECT_FALSE(h["families"]["liquid"]["E11"][s14]["left_out"].empty());
}

TEST(Selection, SweepFileOverridesAndBadTablesAreErrors) {
  const auto dir = std::filesystem::temp_directory_path() / ("ws_sel_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir / name) << text;
    return dir / name;
  };
  const Selection s = Selection::from_toml(write("ok.toml", "scene = \"quick\"\n[laws.E10]\nvb_nl = [0, 20]\n"
                                                            "[laws.mu]\nmodels = [\"liquid\", \"linear\"]\n"));
  EXPECT_EQ(s["E10"].vb_max, 20.0);
  EXPECT_EQ(s["E10"].refuses("liquid", 0.02, 75.0), "V_b = 75 nl not in [0, 20] nl");
  EXPECT_EQ(s["E10"].refuses("liquid", 0.02, 20.0), "");
  EXPECT_EQ(s["mu"].families.size(), 2u);
  EXPECT_EQ(s["mu"].gamma_max, 0.04);  // the defaults stay where the table is silent
  EXPECT_EQ(s["E11"].gamma_max, 0.04);
  EXPECT_EQ(Selection::from_toml(write("none.toml", "scene = \"quick\"\n"))["E18"].gamma_min, 0.02);
  // A list of values admits those and not the ones between them.
  const Selection v = Selection::from_toml(write("values.toml", "[laws.E10]\ngamma_values = [0.02, 0.04]\n"));
  EXPECT_EQ(v["E10"].refuses("liquid", 0.04, 14.0), "");
  EXPECT_EQ(v["E10"].refuses("liquid", 0.03, 14.0), "gamma = 0.03 N/m not among 0.02, 0.04 N/m");
  try {
    Selection::from_toml(write("bad.toml", "[laws.E99]\ngamma = [0, 1]\n[laws.E10]\nvb = [0, 1]\n"
                                           "[laws.E11]\ngamma = [0.04, 0.01]\n"));
    FAIL();
  } catch (const ws::InputError& e) {
    ASSERT_EQ(e.messages().size(), 3u) << e.what();
    const std::string all = e.what();
    EXPECT_NE(all.find("laws.E99: unknown law"), std::string::npos) << all;
    EXPECT_NE(all.find("laws.E10.vb: unknown key"), std::string::npos) << all;
    EXPECT_NE(all.find("laws.E11.gamma = 0.04, 0.01: expected [min, max]"), std::string::npos) << all;
  }
}

TEST(Selection, LawsNotATableEmptyModelsAndUnknownModelsAreErrors) {  // issue 32 item 10
  const auto dir = std::filesystem::temp_directory_path() / ("ws_sel10_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto message = [&](const std::string& text) {
    std::ofstream(dir / "s.toml") << text;
    try {
      Selection::from_toml(dir / "s.toml");
    } catch (const ws::InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message("laws = 3\n").find("laws: expected a table"), std::string::npos);
  EXPECT_NE(message("laws = \"all\"\n").find("found a string"), std::string::npos);
  EXPECT_NE(message("[laws.mu]\nmodels = []\n").find("laws.mu.models: an empty list"), std::string::npos);
  const std::string unknown = message("[laws.E10]\nmodels = [\"liquid\", \"wet\"]\n");
  EXPECT_NE(unknown.find("laws.E10.models: \"wet\": not a model family; allowed dry, linear, linear:equal-distance, "
                         "linear:equal-energy, liquid"), std::string::npos)
      << unknown;
  EXPECT_NE(message("[laws.E10]\nmodels = [3]\n").find("laws.E10.models: a value that is not a string"),
            std::string::npos);
  EXPECT_EQ(message("[laws.E10]\nmodels = [\"linear:equal-energy\", \"dry\"]\n"), "accepted");
}

// E53: replicas of one point enter once, as their mean; the pooled spread replaces every
// point's fit error where it is larger (the replicas' mean: divided by sqrt(n)).
TEST(Replicas, MeanAndPooledSpreadReplaceTheFitError) {
  std::vector<RunSummary> runs = sweep(7, 0.02);
  const auto it = std::find_if(runs.begin(), runs.end(), [](const RunSummary& r) { return r.source == "g0.02_v14"; });
  ASSERT_NE(it, runs.end());
  const RunSummary base = *it;
  const double d = 0.15, dmu = 0.03, dT = 40.0;  // far above the fit errors 0.02, 0.01, sigma_T
  for (int s : {+1, -1}) {
    RunSummary r = base;
    r.source = fmt::format("g0.02_v14_s{}", s > 0 ? 2 : 3);
    r.c += s * d;
    r.mu += s * dmu;
    r.torque += s * dT;
    runs.push_back(r);
  }
  LawsOptions opt;
  opt.allow_partial = true;
  const json doc = fit_laws(runs, opt);
  const json& rep = doc.at("replicas");
  // Deviations 0, +d, -d from the mean over 3 - 1 degrees of freedom: the spread is d.
  EXPECT_EQ(rep.at("dof").get<int>(), 2);
  EXPECT_NEAR(rep.at("spread").at("c_star").get<double>(), d, 1e-12);
  EXPECT_NEAR(rep.at("spread").at("mu").get<double>(), dmu, 1e-12);
  EXPECT_NEAR(rep.at("spread").at("torque_star").get<double>(), dT, 1e-9);
  ASSERT_EQ(rep.at("points").size(), 1u);
  const json& pt = rep.at("points")[0];
  EXPECT_EQ(pt.at("n").get<int>(), 3);
  EXPECT_NEAR(pt.at("mean").at("c_star").get<double>(), base.c, 1e-12);
  EXPECT_NEAR(pt.at("stderr").at("c_star").get<double>(), d / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(pt.at("stderr").at("mu").get<double>(), dmu / std::sqrt(3.0), 1e-12);

  // In E10 at 0.02 N/m the merged point is one point (not three) with error d / sqrt(3);
  // every other point's fit error 0.02 is raised to the spread d.
  const json& e10 = doc.at("/families/liquid/E10/gamma=0.02"_json_pointer);
  ASSERT_EQ(e10.at("status"), "fitted");
  const auto& names = e10.at("runs");
  const auto& sigma = e10.at("data").at("sigma");
  int merged = 0;
  for (std::size_t i = 0; i < names.size(); ++i) {
    const std::string n = names[i];
    if (n.find(" + ") != std::string::npos) {
      ++merged;
      EXPECT_EQ(n, "g0.02_v14 + g0.02_v14_s2 + g0.02_v14_s3");
      EXPECT_NEAR(sigma[i].get<double>(), d / std::sqrt(3.0), 1e-12);
    } else {
      EXPECT_NEAR(sigma[i].get<double>(), d, 1e-12) << n;
    }
  }
  EXPECT_EQ(merged, 1);
  EXPECT_EQ(names.size(), 9u);  // the 9 volumes > 0 of kVolumes, the replicas counted once
}

TEST(Replicas, WithoutReplicasTheFitErrorsStand) {
  const std::vector<RunSummary> runs = sweep(7, 0.02);
  LawsOptions opt;
  opt.allow_partial = true;
  const json doc = fit_laws(runs, opt);
  EXPECT_EQ(doc.at("replicas").at("dof").get<int>(), 0);
  EXPECT_TRUE(doc.at("replicas").at("points").empty());
  for (const auto& s : doc.at("/families/liquid/E10/gamma=0.02/data/sigma"_json_pointer))
    EXPECT_NEAR(s.get<double>(), 0.02, 1e-15);
}

// Issue 28: the study's definitions, each with a known answer.

TEST(Laws, E17WithOneBandPressureIsTheStudysAndIndependentOfMu) {
  // Torques from E14 with one band pressure P0 for every run, but each run's own P_avg* scattered
  // by +-2 (as the band's mean pressure scatters between runs): one P_avg recovers e = p exactly,
  // each run's own P_avg carries mu times the scatter into every point.
  const Truth t;
  auto runs = sweep(7, 1e-4);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-2.0, 2.0);
  double mean_p = 0.0;
  for (auto& r : runs) {
    r.p_avg = t.p_avg + U(rng);
    mean_p += r.p_avg / static_cast<double>(runs.size());
  }
  const json doc = fit_laws(runs, all_runs());
  const json& one = doc["families"]["liquid"]["E17"];
  const json& per = doc["families"]["liquid"]["E17_per_run_P_avg"];
  ASSERT_EQ(one["status"], "fitted");
  ASSERT_EQ(per["status"], "fitted");
  EXPECT_NEAR(one["P_avg"]["value"].get<double>(), mean_p, 1e-12);
  EXPECT_EQ(one["P_avg"]["n_points"].get<int>(), static_cast<int>(runs.size()));
  EXPECT_NEAR(one["value"].get<double>(), t.p, 0.01 * t.p);
  // c_eq - c_eq0 = (T - T0)/M whatever mu: the points carry only the torque noise
  EXPECT_LT(one["residual"]["chi2_red"].get<double>(), 3.0);
  EXPECT_GT(per["residual"]["chi2_red"].get<double>(), 100.0 * one["residual"]["chi2_red"].get<double>());
  EXPECT_DOUBLE_EQ(per["residual"]["birge"].get<double>(), std::sqrt(per["residual"]["chi2_red"].get<double>()));
  // the option swaps which variant is "E17"
  LawsOptions o = all_runs();
  o.e17_p_avg = P_avg::per_run;
  const json doc2 = fit_laws(runs, o);
  EXPECT_DOUBLE_EQ(doc2["families"]["liquid"]["E17"]["value"].get<double>(), per["value"].get<double>());
  EXPECT_DOUBLE_EQ(doc2["families"]["liquid"]["E17_one_P_avg"]["value"].get<double>(), one["value"].get<double>());
  EXPECT_EQ(parse_p_avg("per-run"), P_avg::per_run);
  EXPECT_THROW(parse_p_avg("each"), ws::InputError);
}

TEST(Laws, FitsThroughTheOriginFlagAnInterceptBeyondTwoSigma) {
  // Every c* offset by 0.3 (as a cohesionless bed's intercept would offset them): c0* = (c0/gamma)
  // gamma* + 0.3, which the proportional fit absorbs and the free fit finds.
  const Truth t;
  auto runs = sweep(5, 0.002);
  for (auto& r : runs) r.c += 0.3;
  const json doc = fit_laws(runs, all_runs());
  const json& fi = doc["families"]["liquid"]["c0_over_gamma"]["free_intercept"];
  EXPECT_NEAR(fi["intercept"]["value"].get<double>(), 0.3, 0.02);
  EXPECT_NEAR(fi["slope"]["value"].get<double>(), t.c0g, 0.05);
  EXPECT_GT(fi["z"].get<double>(), 2.0);
  EXPECT_TRUE(fi["differs"].get<bool>());
  // E12 subtracts c0* per surface tension: the offset cancels, its intercept is zero within 2 sigma
  const json& e12 = doc["families"]["liquid"]["E12"]["free_intercept"];
  EXPECT_LT(std::abs(e12["z"].get<double>()), 2.0) << e12.dump();
  EXPECT_FALSE(e12["differs"].get<bool>());
  // without the offset nothing is flagged
  const json clean = fit_laws(sweep(5, 0.002), all_runs());
  EXPECT_FALSE(clean["families"]["liquid"]["c0_over_gamma"]["free_intercept"]["differs"].get<bool>());
  EXPECT_LT(std::abs(clean["families"]["liquid"]["c0_over_gamma"]["free_intercept"]["intercept"]["value"].get<double>()), 0.01);
}

TEST(Laws, ReducedChiSquareAndBirgeFactorOfEveryFit) {
  // Points scattered 5x beyond their quoted errors: chi2_red ~ 25, Birge ~ 5; at the quoted
  // scatter chi2_red ~ 1 and the Birge factor is 1 (never below).
  auto runs = sweep(21, 0.01);
  for (auto& r : runs) r.c_se = 0.002;
  const json doc = fit_laws(runs, all_runs());
  const json& res = doc["cohesion"]["p"]["residual"];
  EXPECT_NEAR(res["chi2_red"].get<double>(), res["rss"].get<double>() / res["dof"].get<double>(), 1e-12);
  EXPECT_GT(res["chi2_red"].get<double>(), 12.0);
  EXPECT_LT(res["chi2_red"].get<double>(), 50.0);
  EXPECT_NEAR(res["birge"].get<double>(), std::sqrt(res["chi2_red"].get<double>()), 1e-12);
  const json ok = fit_laws(sweep(21, 0.01), all_runs());
  EXPECT_GE(ok["cohesion"]["p"]["residual"]["birge"].get<double>(), 1.0);
  EXPECT_LT(ok["cohesion"]["p"]["residual"]["chi2_red"].get<double>(), 2.0);
}

TEST(Laws, E13WithOneSharedIntercept) {
  // T* = l(V_b) gamma* + t with one t: recovered from the liquid runs and a dry run at gamma* = 0.
  const Truth t;
  auto runs = sweep(9, 0.002);
  RunSummary dry = runs.front();
  dry.source = "dry";
  dry.family = "dry";
  dry.gamma = dry.gamma_star = dry.vb_nl = dry.sc_star = dry.energy_star = dry.f_max = 0.0;
  dry.c = 0.0;
  const double M = m_star();
  dry.torque = macro_torque(M, t.mu, t.p_avg, 0.0);
  runs.push_back(dry);
  const json doc = fit_laws(runs, all_runs());
  const json& j = doc["families"]["liquid"]["E13_shared_t"];
  ASSERT_EQ(j["status"], "fitted") << j.dump();
  EXPECT_EQ(j["vb_nl"].size(), kVolumes.size());
  const auto [tv, tse] = estimate(doc, "/families/liquid/E13_shared_t/parameters/t");
  EXPECT_NEAR(tv, M * t.mu * t.p_avg, 3.0 * tse);
  EXPECT_NEAR(tv, M * t.mu * t.p_avg, 0.02 * M * t.mu * t.p_avg);
  const ws::Scales sc;
  for (double vb : {0.0, 14.0, 200.0}) {
    const double s = ws::dem::law::rupture_distance(vb * ws::kNanolitre, kTheta) / sc.d_p;
    const auto [l, lse] = estimate(doc, fmt::format("/families/liquid/E13_shared_t/parameters/l(V_b={:g} nl)", vb));
    EXPECT_NEAR(l, M * (t.c0g + t.p * s), 3.0 * lse) << vb;
    EXPECT_NEAR(l, M * (t.c0g + t.p * s), 0.03 * M * (t.c0g + t.p * s)) << vb;
  }
  // 50 liquid points and the dry one: 10 slopes and one t
  EXPECT_EQ(j["n_points"].get<int>(), 51);
  EXPECT_EQ(j["residual"]["dof"].get<int>(), 51 - 11);
}

TEST(Laws, YieldInterceptAtAFixedMu) {
  // E8 on points (P_i, tau_i): the intercept with the slope fixed at mu0 is mean(tau) - mu0 mean(P)
  // (equal weights), which the covariance identity must reproduce exactly.
  const std::vector<double> P{4.5, 6.0, 8.0, 11.0, 15.0}, tau{1.05, 1.22, 1.55, 1.98, 2.61};
  double mp = 0, mt = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < P.size(); ++i) mp += P[i] / 5.0, mt += tau[i] / 5.0;
  for (std::size_t i = 0; i < P.size(); ++i) sxx += (P[i] - mp) * (P[i] - mp), sxy += (P[i] - mp) * (tau[i] - mt);
  const double mu = sxy / sxx, c = mt - mu * mp, s2 = 0.01 * 0.01;
  RunSummary r;
  r.mu = mu;
  r.c = c;
  r.cov_mu_mu = s2 / sxx;
  r.cov_mu_c = -s2 * mp / sxx;
  r.cov_c_c = s2 * (1.0 / 5.0 + mp * mp / sxx);
  const auto [c0, se0] = r.c_star_at_mu(0.18);
  EXPECT_NEAR(c0, mt - 0.18 * mp, 1e-12);
  EXPECT_NEAR(se0, 0.01 / std::sqrt(5.0), 1e-12);  // the mean's error alone
  const auto [cs, ss] = r.c_star_at_mu(mu);
  EXPECT_NEAR(cs, c, 1e-12);
  EXPECT_TRUE(std::isnan(RunSummary{}.c_star_at_mu(0.2).first));  // no covariance: not a number
}

// E58: the torque basis's reference mu. Every run's E8 mu is 0.012 below the band friction
// mu_T that the torques belong to, so each c_T* at its own mu carries -dc/dmu * 0.012 of false
// cohesion (the dry runs too). mu_T of the dry runs removes it; E8's mu (--torque-mu macro) keeps
// it in every c0*; without a dry run the laws fall back to E8's mu and say so.
TEST(Laws, TorqueBasisAtTheDryRunsMuT) {
  const Truth t;
  const double bias = 0.012, slope = -12.0, se_T = 0.004;
  auto as_torque = [&](RunSummary& r, double c_true, double mu_run) {
    r.torque_basis = true;
    r.mu = mu_run;
    r.c = c_true + slope * (mu_run - t.mu);  // c_T*(mu) is linear in mu with slope dc_T*/dmu
    r.c_dmu = slope;
    r.c_se_torque = r.c_se = se_T;
  };
  auto runs = sweep(31, 0.0);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    RunSummary& r = runs[i];
    as_torque(r, r.gamma_star * (t.c0g + t.p * r.sc_star), t.mu - bias + 0.002 * std::sin(double(i)));
  }
  const auto liquid_only = runs;
  for (int s = 1; s <= 3; ++s) {
    RunSummary dry = runs.front();
    dry.source = fmt::format("dry_s{}", s);
    dry.family = "dry";
    dry.gamma = dry.gamma_star = dry.vb_nl = dry.sc_star = dry.energy_star = dry.f_max = 0.0;
    as_torque(dry, 0.0, t.mu - bias + 0.001 * s);
    runs.push_back(dry);
  }
  LawsOptions opt = all_runs();
  opt.basis = ws::calib::CohesionBasis::torque;
  const json doc = fit_laws(runs, opt);
  ASSERT_EQ(doc["mu"]["law"], "E58") << doc["mu"].dump();
  EXPECT_NEAR(doc["mu"]["value"].get<double>(), t.mu, 1e-12);  // each dry run's c_T*(mu_T) = 0
  EXPECT_NEAR(doc["mu"]["stderr"].get<double>(), se_T / std::abs(slope) / std::sqrt(3.0), 1e-12);
  EXPECT_EQ(doc["mu"]["runs"].size(), 3u);
  EXPECT_NEAR(doc["mu_E8"]["value"].get<double>(), t.mu - bias, 0.002);
  EXPECT_NEAR(doc["cohesion_basis"]["reference_mu"]["value"].get<double>(), t.mu, 1e-12);
  EXPECT_NEAR(doc["families"]["dry"]["c_star"]["value"].get<double>(), 0.0, 1e-12);
  EXPECT_NEAR(doc["cohesion"]["c0_over_gamma"]["value"].get<double>(), t.c0g, 1e-9);
  EXPECT_NEAR(doc["cohesion"]["p"]["value"].get<double>(), t.p, 1e-9);

  // E8's mu: every c_T* keeps about -slope * bias = 0.144 of false cohesion, c0/gamma* with it.
  opt.torque_mu = ws::calib::TorqueMu::macro;
  const json e8 = fit_laws(runs, opt);
  EXPECT_EQ(e8["mu"]["law"], "E8");
  EXPECT_NEAR(e8["families"]["dry"]["c_star"]["value"].get<double>(), -slope * bias, 0.03);
  EXPECT_GT(e8["cohesion"]["c0_over_gamma"]["value"].get<double>() - t.c0g, 0.05);

  // No dry run: E8's mu, with the reason.
  opt.torque_mu = ws::calib::TorqueMu::dry;
  const json none = fit_laws(liquid_only, opt);
  EXPECT_EQ(none["mu"]["law"], "E8");
  EXPECT_NE(none["cohesion_basis"]["reference_mu"]["why"].get<std::string>().find("no dry run"), std::string::npos);
  EXPECT_THROW(ws::calib::parse_torque_mu("wet"), ws::InputError);
}

// A run whose c_T is not defined (wetshear-continuum invert: "no band solution") is left out of
// every law with its reason; the laws are those of the other runs.
TEST(Laws, TorqueBasisLeavesOutARunWithoutABandSolution) {
  const Truth t;
  auto runs = sweep(31, 0.0);
  for (auto& r : runs) {
    r.torque_basis = true;
    r.c = r.gamma_star * (t.c0g + t.p * r.sc_star);
    r.c_dmu = 0.0;  // the reference mu moves with the extra run's mu; c_T* must not move with it
    r.c_se_torque = r.c_se = 0.004;
  }
  LawsOptions opt = all_runs();
  opt.basis = ws::calib::CohesionBasis::torque;
  const json ref = fit_laws(runs, opt);
  RunSummary nb = runs[7];
  nb.source = "flat.ct.json";
  nb.gamma = 1.0;  // a point of its own (a replica's cohesion would be merged over the defined ones)
  nb.gamma_star = 1.0 / ws::Scales{}.surface_tension();
  nb.c = nb.c_se = nb.c_dmu = nb.c_se_torque = NAN;
  nb.c_undefined = "c_T is not defined for this run: test";
  runs.push_back(nb);
  nb.source = "flat_v0.ct.json";  // and its V_b = 0 run (c0* at 1 N/m), as the study sweep has
  nb.vb_nl = nb.sc_star = nb.energy_star = 0.0;
  runs.push_back(nb);
  const json doc = fit_laws(runs, opt);
  EXPECT_EQ(doc["cohesion"]["p"]["value"].get<double>(), ref["cohesion"]["p"]["value"].get<double>());
  EXPECT_EQ(doc["cohesion"]["c0_over_gamma"]["value"].get<double>(),
            ref["cohesion"]["c0_over_gamma"]["value"].get<double>());
  EXPECT_NE(doc.dump().find("c_T is not defined for this run: test"), std::string::npos);
}

namespace {

/// A `wetshear-calibrate box` document (schema wetshear-calibrate/box/1) of one parameter point: E8's
/// mu and c* with their covariance (points at P* 4 ... 19: mu and c* anti-correlated).
json box_document(const std::string& family, double gamma, double vb, double mu, double c, double se) {
  const ws::Scales sc;
  const double sc_star = gamma > 0.0 ? ws::dem::law::rupture_distance(vb * ws::kNanolitre, kTheta) / sc.d_p : 0.0;
  const double f_max = gamma > 0.0 ? ws::dem::law::bridge_max_force(sc.d_p, gamma, kTheta) : 0.0;
  const double energy =
      gamma > 0.0 ? ws::dem::law::capillary_energy(0.5 * sc.d_p, vb * ws::kNanolitre, kTheta, f_max) / sc.energy() : 0.0;
  const double var_mu = 1e-4, p_w = 11.0;  // c*(mu0) = c* + (mu - mu0) P_w*: cov(mu, c*) = -P_w* var(mu)
  return {{"schema", "wetshear-calibrate/box/1"},
          {"instrument", "shear-box"},
          {"model", {{"family", family}, {"gamma_N_m", gamma}, {"gamma_star", gamma / sc.surface_tension()},
                     {"S_c_star", sc_star}, {"vb_nl", vb}, {"energy_star", energy}, {"f_max_N", f_max}}},
          {"scales", {{"d_p_m", sc.d_p}, {"rho_kg_m3", sc.rho}, {"g_m_s2", sc.g}, {"stress_Pa", sc.stress()}}},
          {"yield", {{"mu", {{"value", mu}, {"stderr", std::sqrt(var_mu)}}},
                     {"c_star", {{"value", c}, {"stderr", se}}},
                     {"covariance", {{"mu_mu", var_mu}, {"mu_c_star", -p_w * var_mu}, {"c_star_c_star", se * se}}}}},
          {"solid_fraction", {{"value", 0.6}}}};
}

}  // namespace

// Box points feed the laws (issue 31): synthetic box documents with a known mu, c0/gamma and p give
// them back in E8's mu, c0* per gamma (E43), E10 (a = gamma* p), E11, E12, E18; the laws of the
// ring's torque and band are "not defined", not numbers.
TEST(Laws, BoxDocumentsRecoverKnownLaws) {
  const ws::Scales sc;
  const double mu = 0.21, c0g = 0.8, p = 2.5;
  std::mt19937_64 rng(31);
  std::normal_distribution<double> N(0.0, 1.0);
  std::vector<RunSummary> runs;
  const double se = 0.003;
  for (double g : {0.02, 0.04})
    for (double vb : {0.0, 1.0, 4.2, 14.0, 75.0}) {
      const double gs = g / sc.surface_tension();
      const double sc_star = ws::dem::law::rupture_distance(vb * ws::kNanolitre, kTheta) / sc.d_p;
      const json doc = box_document("liquid", g, vb, mu + 0.01 * N(rng), gs * (c0g + p * sc_star) + se * N(rng), se);
      runs.push_back(summary_from_json(doc, fmt::format("liquid_g{}_v{}.box.json", g, vb)));
    }
  runs.push_back(summary_from_json(box_document("dry", 0.0, 0.0, mu, 0.02, se), "dry.box.json"));
  EXPECT_TRUE(runs.front().box);
  EXPECT_TRUE(std::isnan(runs.front().torque));
  const json doc = fit_laws(runs, all_runs());
  EXPECT_EQ(doc["instrument"], "shear-box");
  const std::string L = "/families/liquid";
  const std::vector<Check> truth = {{"/mu", mu},
                                    {"/cohesion/p", p},
                                    {"/cohesion/c0_over_gamma", c0g},
                                    {L + "/E12", p},
                                    {L + "/E18/parameters/g", p},
                                    {L + "/E18/parameters/h", 0.0},
                                    {L + "/c0/gamma=0.02", c0g * 0.02 / sc.surface_tension()},
                                    {L + "/E10/gamma=0.02", 0.02 / sc.surface_tension() * p},
                                    {L + "/E10/gamma=0.04", 0.04 / sc.surface_tension() * p},
                                    {L + "/E11/S_c_star=" + key(ws::dem::law::rupture_distance(14e-12, kTheta) / sc.d_p) +
                                         "/parameters/alpha", 1.0},
                                    {"/families/dry/c_star", 0.02}};
  for (const auto& c : truth) {
    const auto [v, s] = estimate(doc, c.pointer);
    EXPECT_NEAR(v, c.truth, 3.0 * s) << c.pointer;
    EXPECT_NEAR(v, c.truth, 0.05 * std::abs(c.truth) + 0.01) << c.pointer;
    EXPECT_GT(s, 0.0) << c.pointer;
  }
  for (const char* law : {"/E13_shared_t", "/E17", "/E17_per_run_P_avg"}) {
    const json& j = doc.at(json::json_pointer(L + law));
    EXPECT_EQ(j["status"], "not defined") << law;
    EXPECT_NE(j["reason"].get<std::string>().find("shear-box"), std::string::npos) << law;
    EXPECT_FALSE(j.contains("value")) << law;
  }
  for (const auto& [k, e13] : doc["families"]["liquid"]["E13"].items()) EXPECT_EQ(e13["status"], "not defined") << k;
  EXPECT_EQ(doc["geometry"]["status"], "not defined");
  EXPECT_NE(doc["not_defined"]["laws"].dump().find("E14"), std::string::npos);
  EXPECT_NEAR(doc["density"]["solid_fraction"]["value"].get<double>(), 0.6, 1e-12);
  // E8's intercept at the macroscopic mu from the box point's covariance (§7.2 after E42).
  EXPECT_TRUE(doc["mu_by_run"][0]["c_star_at_mu_macro"]["value"].is_number());
}

TEST(Laws, BoxDocumentsRefuseTheTorqueBasisAndRingDocuments) {
  const json box = box_document("liquid", 0.02, 14.0, 0.2, 0.5, 0.01);
  try {
    summary_from_json(box, "p.box.json", CohesionBasis::torque);
    FAIL();
  } catch (const ws::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("torque basis"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("p.box.json"), std::string::npos) << e.what();
  }
  auto runs = sweep(1, 0.01);
  runs.push_back(summary_from_json(box, "p.box.json"));
  try {
    fit_laws(runs, all_runs(true));
    FAIL();
  } catch (const ws::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("separate `laws` calls"), std::string::npos) << e.what();
  }
}
