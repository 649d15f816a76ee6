// SPDX-License-Identifier: GPL-3.0-or-later
// Golden regression: committed band data (tests/calibrate/data/band_golden.csv) and
// reference yield-law results (band_golden_reference.json), compared to 1e-8 relative.
// Regenerate deliberately with WS_WRITE_GOLDEN=1 (writes the reference only; the
// band data are generated once if missing and then kept).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

#include "calibrate/json_io.hpp"
#include "calibrate/yield_fit.hpp"

using namespace ws::calib;
namespace fs = std::filesystem;

namespace {

const fs::path kData = fs::path(WS_SOURCE_DIR) / "tests/calibrate/data";

void read_csv(const fs::path& p, std::vector<double>& P, std::vector<double>& tau) {
  std::ifstream in(p);
  ASSERT_TRUE(in) << p;
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line, "P_star,tau_star");
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    double a, b;
    char comma;
    ls >> a >> comma >> b;
    P.push_back(a);
    tau.push_back(b);
  }
}

nlohmann::json result(const YieldFit& f) {
  return {{"mu", f.mu}, {"mu_stderr", f.mu_se}, {"c", f.c}, {"c_stderr", f.c_se},
          {"rss", f.fit.rss}, {"n_points", f.fit.n_points}};
}

void expect_rel(double got, double want, const std::string& what) {
  EXPECT_NEAR(got, want, 1e-8 * std::abs(want)) << what;
}

}  // namespace

TEST(Golden, YieldLawOnCommittedBandData) {
  const fs::path csv = kData / "band_golden.csv", ref = kData / "band_golden_reference.json";
  if (!fs::exists(csv)) {  // one-off generation: mu = 0.16, c* = 0.45, noise 0.05, 10 % outliers
    std::mt19937_64 rng(2024);
    std::uniform_real_distribution<double> U(1.0, 14.0);
    std::normal_distribution<double> N(0.0, 0.05);
    std::ofstream out(csv);
    out << "P_star,tau_star\n";
    out.precision(17);
    for (int i = 0; i < 60; ++i) {
      const double p = U(rng);
      out << p << ',' << 0.16 * p + 0.45 + N(rng) + (i % 10 == 3 ? 1.0 : 0.0) << '\n';
    }
  }
  std::vector<double> P, tau;
  read_csv(csv, P, tau);
  ASSERT_EQ(P.size(), 60u);
  const YieldFit plain = fit_yield(P, tau);
  const YieldFit cauchy = fit_yield(P, tau, kDefaultPMin, LossSpec::parse("cauchy:0.1"));

  // Independent check of the plain fit: closed-form ordinary least squares.
  double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < P.size(); ++i)
    if (P[i] > kDefaultPMin) {
      n += 1;
      sx += P[i];
      sy += tau[i];
      sxx += P[i] * P[i];
      sxy += P[i] * tau[i];
    }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx), icpt = (sy - slope * sx) / n;
  expect_rel(plain.mu, slope, "OLS slope");
  expect_rel(plain.c, icpt, "OLS intercept");
  const double s2 = plain.fit.rss / (n - 2);
  expect_rel(plain.mu_se, std::sqrt(s2 * n / (n * sxx - sx * sx)), "OLS slope stderr");
  expect_rel(plain.c_se, std::sqrt(s2 * sxx / (n * sxx - sx * sx)), "OLS intercept stderr");

  const nlohmann::json now = {{"plain", result(plain)}, {"cauchy_0.1", result(cauchy)}};
  if (std::getenv("WS_WRITE_GOLDEN") != nullptr || !fs::exists(ref)) {
    write_json_atomic(ref, now);
    GTEST_SKIP() << "wrote " << ref << "; commit it";
  }
  const nlohmann::json want = read_json(ref);
  for (const char* k : {"plain", "cauchy_0.1"})
    for (const char* q : {"mu", "mu_stderr", "c", "c_stderr", "rss"})
      expect_rel(now[k][q].get<double>(), want[k][q].get<double>(), std::string(k) + "." + q);
  EXPECT_EQ(now["plain"]["n_points"], want["plain"]["n_points"]);
  // the physics in the reference: mu near 0.16, cohesion near 0.45 (Cauchy ignores the outliers)
  EXPECT_NEAR(want["cauchy_0.1"]["mu"].get<double>(), 0.16, 0.01);
  EXPECT_NEAR(want["cauchy_0.1"]["c"].get<double>(), 0.45, 0.06);
}
