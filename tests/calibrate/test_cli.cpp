// SPDX-License-Identifier: GPL-3.0-or-later
// The wetshear-calibrate program end to end on synthetic run files, and its exit codes.
#include <gtest/gtest.h>
#include <hdf5.h>
#include <sys/wait.h>

#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "calibrate/json_io.hpp"
#include "calibrate/macro_torque.hpp"
#include "common/h5.hpp"
#include "dem/contact/adhesion.hpp"
#include "stats.hpp"
#include "synthetic_run.hpp"

using namespace ws::calib;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const std::string kExe = std::string(WS_BINARY_DIR) + "/bin/wetshear-calibrate";

struct Result {
  int rc;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Result run(const std::string& args) {
  static int k = 0;
  const fs::path d = test::temp_dir("cli");
  const fs::path o = d / ("out" + std::to_string(k)), e = d / ("err" + std::to_string(k++));
  const int status = std::system((kExe + " " + args + " >" + o.string() + " 2>" + e.string()).c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(o), slurp(e)};
}

const double kC0g = 1.0, kP = 3.0, kMu = 0.16;

test::SyntheticRun liquid(double gamma, double vb, unsigned seed) {
  test::SyntheticRun s;
  s.gamma = gamma;
  s.vb_nl = vb;
  s.seed = seed;
  s.mu = kMu;
  const ws::Scales sc = s.scales();
  const double sc_star = ws::dem::law::rupture_distance(vb * ws::kNanolitre, 20.0 * std::numbers::pi / 180.0) / sc.d_p;
  s.c_star = gamma / sc.surface_tension() * (kC0g + kP * sc_star);  // c*(V_b, gamma) = gamma* (c0/gamma + p S_c*)
  s.torque_star = 5e4 + 1e4 * s.c_star;
  return s;
}

std::string join(const std::vector<fs::path>& v) {
  std::ostringstream s;
  for (const auto& p : v) s << ' ' << p.string();
  return s.str();
}

}  // namespace

TEST(Cli, HelpAndVersion) {
  const Result h = run("--help");
  EXPECT_EQ(h.rc, 0);
  EXPECT_NE(h.out.find("equivalence"), std::string::npos);
  const Result v = run("--version");
  EXPECT_EQ(v.rc, 0);
  EXPECT_EQ(v.out.rfind("wetshear-calibrate ", 0), 0u) << v.out;
  EXPECT_EQ(run("run --help").rc, 0);
  EXPECT_EQ(run("").rc, 2);  // a subcommand is required
  EXPECT_EQ(run("frobnicate").rc, 2);
}

TEST(Cli, EquivalenceCsv) {
  const Result r = run("equivalence --gamma 0.02 --vb-nl 0,14");
  ASSERT_EQ(r.rc, 0) << r.err;
  const auto rows = test::lines(r.out);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0], "vb_nl,sc_star,kc_equal_distance,kc_equal_energy,energy_star");
  EXPECT_EQ(rows[1], "0,0,inf,inf,0");
  const std::string& fourteen = rows[2];
  // 14 nl, gamma 0.02, d 2.2 mm: S_c = 1.17453 * 14e-12^(1/3) m, f_max = 1.29893e-4 N
  double vb, sc, kd, ke, es;
  char c;
  std::istringstream row(fourteen);
  row >> vb >> c >> sc >> c >> kd >> c >> ke >> c >> es;
  const double scm = (1 + std::numbers::pi / 18) * std::cbrt(14e-12), fmax = std::numbers::pi * 2.2e-3 * 0.02 * std::cos(std::numbers::pi / 9);
  EXPECT_NEAR(sc, scm / 2.2e-3, 1e-8);
  EXPECT_NEAR(kd, fmax / scm, 1e-8);
  EXPECT_NEAR(ke, 0.8447846096, 1e-8);  // f_max^2 / (2E), E from (E7); cross-checked by quadrature in test_equivalence
  EXPECT_NEAR(es, fmax * fmax / (2 * ke) / (ws::Scales{}.torque()), 1e-8);
  EXPECT_EQ(run("equivalence --gamma -1 --vb-nl 1").rc, 2);
  EXPECT_EQ(run("equivalence --gamma 0.02 --vb-nl 1 --theta-deg 95").rc, 2);
}

namespace {

/// RunAndLawsEndToEnd: one per-run document in detail (liquid(0.04, 14.0, 9), the ninth run).
void check_run_document(const json& one, const test::SyntheticRun& s) {
  EXPECT_EQ(one["schema"], "wetshear-calibrate/run/1");
  EXPECT_EQ(one["model"]["family"], "liquid");
  const double mu = one["yield"]["mu"]["value"], mu_se = one["yield"]["mu"]["stderr"];
  const double c = one["yield"]["c_star"]["value"], c_se = one["yield"]["c_star"]["stderr"];
  EXPECT_NEAR(mu, kMu, 3 * mu_se);
  EXPECT_NEAR(c, s.c_star, 3 * c_se);
  EXPECT_LT(c_se, 0.05 * s.c_star);
  EXPECT_GT(one["yield"]["n_points"].get<int>(), 50);
  EXPECT_NEAR(one["solid_fraction"]["value"].get<double>(), 0.6, 1e-12);
  // inertial number over the band: I = gammadot d_p / sqrt(P / rho), all points have P > 0
  const auto& I = one["band"]["inertial_number"];
  EXPECT_EQ(I["n_points"].get<std::size_t>(), one["band"]["n_points"].get<std::size_t>());
  EXPECT_GT(I["median"].get<double>(), 0.0);
  EXPECT_LE(I["min"].get<double>(), I["median"].get<double>());
  EXPECT_LE(I["median"].get<double>(), I["max"].get<double>());
  // band centre and width per height from the erf fit: the prescribed ones
  const auto& heights = one["band"]["heights"];
  ASSERT_EQ(heights.size(), s.nz);
  for (const auto& h : heights) {
    const double z = h["z_m"];
    ASSERT_TRUE(h["erf"]["fitted"].get<bool>());
    EXPECT_NEAR(h["erf"]["centre_m"]["value"].get<double>(), s.band_centre(z), 1e-9);
    EXPECT_NEAR(h["erf"]["width_m"]["value"].get<double>(), s.band_width(z), 1e-9);
  }
  // steady torque: AR(1), phi = 0.8: stderr = 50 sqrt(1.8/0.2) / sqrt(n) = 150 / sqrt(n)
  const double n = one["torque"]["n_samples"];
  EXPECT_NEAR(n, 1948, 1);
  const double T = one["torque"]["mean_star"], T_se = one["torque"]["stderr_star"];
  EXPECT_NEAR(T, s.torque_star, 3 * T_se);
  EXPECT_NEAR(T_se, 150.0 / std::sqrt(n), 0.4 * 150.0 / std::sqrt(n));
  // E16 with the run's own mu equals c* when the torque is M (mu P_avg + c); here it is not, check the formula
  const double M_star = one["geometry"]["M_star"], P_avg = one["band"]["P_avg_star"];
  EXPECT_NEAR(one["torque"]["c_eq_star"].get<double>(), T / M_star - mu * P_avg, 1e-9 * std::abs(T / M_star));
  EXPECT_NEAR(M_star, geometry_factor({0.110, 0.0147, 0.085, s.H_bed}).M / std::pow(2.2e-3, 3), 1e-6);  // E15 at the bed height

}

/// RunAndLawsEndToEnd: LAWS.json and LAWS.h5 across the runs, and a sweep file's selection.
void check_laws(const fs::path& d, const std::vector<fs::path>& calib) {
  const fs::path laws = d / "LAWS.json";
  const Result l = run("laws" + join(calib) + " --out " + laws.string());
  ASSERT_EQ(l.rc, 0) << l.err;
  const json L = read_json(laws);
  EXPECT_NEAR(L["mu"]["value"].get<double>(), kMu, 3 * L["mu"]["stderr"].get<double>());
  EXPECT_LT(L["mu"]["stderr"].get<double>(), 0.002);
  EXPECT_NEAR(L["cohesion"]["p"]["value"].get<double>(), kP, 3 * L["cohesion"]["p"]["stderr"].get<double>());
  EXPECT_NEAR(L["cohesion"]["p"]["value"].get<double>(), kP, 0.1 * kP);
  EXPECT_NEAR(L["cohesion"]["c0_over_gamma"]["value"].get<double>(), kC0g,
              3 * L["cohesion"]["c0_over_gamma"]["stderr"].get<double>());
  EXPECT_NEAR(L["cohesion"]["c0_over_gamma"]["value"].get<double>(), kC0g, 0.05);
  EXPECT_NEAR(L["density"]["solid_fraction"]["value"].get<double>(), 0.6, 1e-12);
  EXPECT_NEAR(L["scales"]["f_g_N"].get<double>(), 1.0939e-4, 1e-8);
  EXPECT_NEAR(L["scales"]["stress_Pa"].get<double>(), 22.6, 0.05);
  EXPECT_EQ(L["scales"]["d_p_m"].get<double>(), 2.2e-3);
  EXPECT_EQ(L["scales"]["rho_kg_m3"].get<double>(), 2000.0);
  EXPECT_EQ(L["scales"]["g_m_s2"].get<double>(), 9.81);
  // The study's selection: E12 within gamma <= 0.04 N/m, the 0.06 runs listed as left out.
  EXPECT_EQ(L["cohesion"]["p"]["runs"].size(), 8u);
  ASSERT_EQ(L["cohesion"]["p"]["left_out"].size(), 4u);
  EXPECT_NE(L["cohesion"]["p"]["left_out"][0]["reason"].get<std::string>().find("gamma = 0.06"), std::string::npos);
  // arrays also in LAWS.h5
  ws::h5::Reader h5(d / "LAWS.h5");
  const auto pg = h5.root().open_group("cohesion").open_group("p");
  EXPECT_NEAR(pg.attr_real("p"), L["cohesion"]["p"]["value"].get<double>(), 1e-12);
  EXPECT_EQ(pg.read("x").size(), 8u);
  // A sweep file's [laws] table widens E12 to every surface tension.
  const fs::path sel = d / "select.toml";
  std::ofstream(sel) << "[laws.E12]\ngamma = [0, 0.1]\n";
  const fs::path laws_all = d / "LAWS_all.json";
  const Result la = run("laws" + join(calib) + " --out " + laws_all.string() + " --select " + sel.string());
  ASSERT_EQ(la.rc, 0) << la.err;
  const json LA = read_json(laws_all);
  EXPECT_EQ(LA["cohesion"]["p"]["runs"].size(), 12u);
  EXPECT_TRUE(LA["cohesion"]["p"]["left_out"].empty());
  // the selection file as LAWS.json records every path: relative to its own folder (beside it here)
  EXPECT_EQ(LA["selection"]["source"], sel.filename().string());
  EXPECT_EQ(LA["inputs"][0], fs::relative(calib[0], d).generic_string());
  std::ofstream(sel) << "[laws.E12]\ngamma = [0.1, 0]\n";
  const Result bad = run("laws" + join(calib) + " --out " + laws_all.string() + " --select " + sel.string());
  EXPECT_EQ(bad.rc, 2);
  EXPECT_NE(bad.err.find("laws.E12.gamma"), std::string::npos) << bad.err;

}

/// RunAndLawsEndToEnd: across-run input the laws refuse: a different geometry, no V_b = 0 run.
void check_degenerate_laws(const fs::path& d, const std::vector<fs::path>& calib) {
  test::SyntheticRun other = liquid(0.02, 0.0, 99);
  other.H = 0.03;
  const fs::path odd = test::write_run(d / "odd.h5", other);
  ASSERT_EQ(run("run " + odd.string()).rc, 0);
  const Result g = run("laws" + join(calib) + " " + (d / "odd.calib.json").string() + " --out " + (d / "x.json").string());
  EXPECT_EQ(g.rc, 2);
  EXPECT_NE(g.err.find("different geometry"), std::string::npos) << g.err;
  std::vector<fs::path> no_zero;
  for (const auto& p : calib)
    if (p.string().find("g0.040000_v0.000000") == std::string::npos) no_zero.push_back(p);
  ASSERT_EQ(no_zero.size(), calib.size() - 1);
  const Result z = run("laws" + join(no_zero) + " --out " + (d / "y.json").string());
  EXPECT_EQ(z.rc, 2);
  EXPECT_NE(z.err.find("no V_b = 0"), std::string::npos) << z.err;
  EXPECT_FALSE(fs::exists(d / "y.json"));
  EXPECT_EQ(run("laws" + join(no_zero) + " --allow-partial --out " + (d / "y.json").string()).rc, 0);
}

}  // namespace

TEST(Cli, RunAndLawsEndToEnd) {
  const fs::path d = test::temp_dir("e2e");
  std::vector<fs::path> runs, calib;
  unsigned seed = 1;
  for (double g : {0.02, 0.04, 0.06})
    for (double vb : {0.0, 1.0, 4.2, 14.0, 75.0}) {
      const fs::path p = d / ("run_g" + std::to_string(g) + "_v" + std::to_string(vb) + ".h5");
      test::write_run(p, liquid(g, vb, seed++));
      runs.push_back(p);
      calib.push_back(fs::path(p).replace_extension(".calib.json"));
    }
  const Result r = run("run" + join(runs));
  ASSERT_EQ(r.rc, 0) << r.err;

  check_run_document(read_json(calib[8]), liquid(0.04, 14.0, 9));
  check_laws(d, calib);
  check_degenerate_laws(d, calib);
}

TEST(Cli, DegenerateRunFilesExitTwo) {
  const fs::path d = test::temp_dir("bad");
  // incomplete file: HDF5 without the completion mark
  const fs::path inc = d / "incomplete.h5";
  {
    const hid_t f = H5Fcreate(inc.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    H5Fclose(f);
  }
  Result r = run("run " + inc.string());
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("did not finish"), std::string::npos) << r.err;

  test::SyntheticRun nan = liquid(0.02, 14.0, 3);
  nan.nan_in_tau = true;
  r = run("run " + test::write_run(d / "nan.h5", nan).string());
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("fields/tau"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("not finite"), std::string::npos) << r.err;

  test::SyntheticRun flat = liquid(0.02, 14.0, 3);
  flat.constant_p = true;
  r = run("run " + test::write_run(d / "flat.h5", flat).string());
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("all P* equal"), std::string::npos) << r.err;

  const fs::path good = test::write_run(d / "good.h5", liquid(0.02, 14.0, 4));
  r = run("run " + good.string() + " --p-min 1000");
  EXPECT_EQ(r.rc, 2);
  EXPECT_NE(r.err.find("fewer points than parameters"), std::string::npos) << r.err;
  EXPECT_EQ(run("run " + good.string() + " --loss tukey").rc, 2);
  EXPECT_EQ(run("run " + (d / "missing.h5").string()).rc, 2);
  EXPECT_FALSE(fs::exists(d / "good.calib.json"));
  // --out and a robust loss
  r = run("run " + good.string() + " --loss huber:0.05 --out " + (d / "g.json").string());
  ASSERT_EQ(r.rc, 0) << r.err;
  EXPECT_EQ(read_json(d / "g.json")["yield"]["loss"], "huber:0.05");
}
