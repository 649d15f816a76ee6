// SPDX-License-Identifier: GPL-3.0-or-later
// E8 (docs/physics.md) yield fit on synthetic band points with known mu and c*.
#include <gtest/gtest.h>

#include <cstdio>
#include <random>

#include "calibrate/yield_fit.hpp"
#include "common/error.hpp"
#include "stats.hpp"

using namespace ws::calib;

namespace {

struct Band {
  std::vector<double> P, tau;
};
Band synthetic(double mu, double c, double noise, unsigned seed, std::size_t n = 120) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 15.0);  // P* spans 0-15 (§11), some below P*_min
  std::normal_distribution<double> N(0.0, noise);
  Band b;
  for (std::size_t i = 0; i < n; ++i) {
    const double p = U(rng);
    b.P.push_back(p);
    b.tau.push_back(mu * p + c + N(rng));
  }
  return b;
}

}  // namespace

TEST(YieldFit, RecoversKnownParametersWithinThreeStderr) {
  const double mu = 0.16, c = 0.45;
  for (double noise : {0.005, 0.2}) {
    for (unsigned seed : {1u, 2u, 3u, 4u}) {
      const Band b = synthetic(mu, c, noise, seed);
      const YieldFit f = fit_yield(b.P, b.tau);
      EXPECT_NEAR(f.mu, mu, 3.0 * f.mu_se) << "noise " << noise << " seed " << seed;
      EXPECT_NEAR(f.c, c, 3.0 * f.c_se) << "noise " << noise << " seed " << seed;
      // Only points above P*_min = 4.42 are used: about (15 - 4.42)/15 of 120.
      EXPECT_GT(f.fit.n_points, 70u);
      EXPECT_LT(f.fit.n_points, 100u);
      EXPECT_EQ(f.fit.dof, f.fit.n_points - 2);
      // The residual rms estimates the noise.
      EXPECT_NEAR(f.fit.rms, noise, 0.25 * noise);
      // A sign error or factor of two in mu or c would fail these:
      EXPECT_NEAR(f.mu, mu, noise < 0.01 ? 0.002 : 0.05);
      EXPECT_NEAR(f.c, c, noise < 0.01 ? 0.02 : 0.4);
    }
  }
}

TEST(YieldFit, StderrMatchesScatterOverSeeds) {
  const double mu = 0.16, c = 0.45;
  for (double noise : {0.005, 0.2}) {
    std::vector<double> mus, cs, mse, cse, cov;
    for (unsigned seed = 100; seed < 400; ++seed) {
      const Band b = synthetic(mu, c, noise, seed);
      const YieldFit f = fit_yield(b.P, b.tau);
      mus.push_back(f.mu);
      cs.push_back(f.c);
      mse.push_back(f.mu_se);
      cse.push_back(f.c_se);
      ASSERT_EQ(f.fit.covariance.size(), 4u);
      cov.push_back(f.fit.covariance[1]);  // cov(mu, c)
    }
    const auto smu = test::stats(mus), sc = test::stats(cs);
    // The stated mu-c covariance against the covariance of the estimates over the seeds:
    // negative (the intercept falls as the slope rises) and of the same size.
    double sample_cov = 0.0;
    for (std::size_t k = 0; k < mus.size(); ++k) sample_cov += (mus[k] - smu.mean) * (cs[k] - sc.mean);
    sample_cov /= static_cast<double>(mus.size() - 1);
    const double stated_cov = test::stats(cov).mean;
    std::printf("yield fit, noise %g: covariance(mu, c) stated %.4g, scatter %.4g\n", noise, stated_cov, sample_cov);
    EXPECT_LT(stated_cov, 0.0);
    EXPECT_NEAR(stated_cov / sample_cov, 1.0, 0.3) << "noise " << noise;
    const double rmu = test::stats(mse).mean / smu.sd, rc = test::stats(cse).mean / sc.sd;
    std::printf("yield fit, noise %g: stderr/scatter mu %.3f, c %.3f\n", noise, rmu, rc);
    EXPECT_NEAR(rmu, 1.0, 0.3) << "noise " << noise;
    EXPECT_NEAR(rc, 1.0, 0.3) << "noise " << noise;
    EXPECT_NEAR(smu.mean, mu, 3.0 * smu.sd / std::sqrt(300.0));
    EXPECT_NEAR(sc.mean, c, 3.0 * sc.sd / std::sqrt(300.0));
  }
}

TEST(YieldFit, RobustLossResistsOutliers) {
  Band b = synthetic(0.16, 0.45, 0.01, 7);
  for (std::size_t i = 0; i < b.tau.size(); i += 10) b.tau[i] += 3.0;  // 10 % outliers
  const YieldFit plain = fit_yield(b.P, b.tau);
  const YieldFit huber = fit_yield(b.P, b.tau, kDefaultPMin, LossSpec::parse("huber:0.05"));
  const YieldFit cauchy = fit_yield(b.P, b.tau, kDefaultPMin, LossSpec::parse("cauchy:0.05"));
  EXPECT_GT(std::abs(plain.c - 0.45), 0.1);  // the outliers pull plain least squares by ~0.3
  EXPECT_NEAR(huber.c, 0.45, 0.05);
  EXPECT_NEAR(cauchy.c, 0.45, 0.02);
  EXPECT_NEAR(cauchy.mu, 0.16, 0.003);
  EXPECT_EQ(huber.fit.loss, "huber:0.05");
  EXPECT_THROW(LossSpec::parse("tukey"), ws::InputError);
  EXPECT_THROW(LossSpec::parse("huber:-1"), ws::InputError);
}

TEST(YieldFit, DegenerateInputIsAnError) {
  // fewer points than parameters: one point above P*_min
  EXPECT_THROW(fit_yield({1.0, 2.0, 5.0}, {0.5, 0.6, 1.2}), ws::InputError);
  // all P equal
  try {
    fit_yield({8.0, 8.0, 8.0, 8.0}, {1.0, 1.1, 1.2, 1.3});
    FAIL() << "all P equal must throw";
  } catch (const ws::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("all P* equal"), std::string::npos) << e.what();
  }
  // NaN
  EXPECT_THROW(fit_yield({5.0, 6.0, std::nan("")}, {1.0, 1.1, 1.2}), ws::InputError);
  // exactly two points: values exact, no degrees of freedom for the standard errors
  const YieldFit two = fit_yield({5.0, 7.0}, {1.0, 1.4});
  EXPECT_NEAR(two.mu, 0.2, 1e-12);
  EXPECT_NEAR(two.c, 0.0, 1e-12);
  EXPECT_TRUE(std::isnan(two.mu_se));
}
