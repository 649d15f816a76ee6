// SPDX-License-Identifier: GPL-3.0-or-later
// Block averaging of a correlated series: AR(1) with a known standard error of the mean.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "calibrate/block_average.hpp"
#include "common/error.hpp"

using namespace ws::calib;

namespace {
std::vector<double> ar1(double phi, double sigma, std::size_t n, unsigned seed, double mean = 3.0) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N(0.0, sigma * std::sqrt(1 - phi * phi));
  std::vector<double> x(n);
  double e = sigma * N(rng) / std::sqrt(1 - phi * phi);
  for (auto& v : x) {
    e = phi * e + N(rng);
    v = mean + e;
  }
  return x;
}
}  // namespace

TEST(BlockAverage, CorrelatedSeriesStandardError) {
  const std::size_t n = 1u << 15;
  for (double phi : {0.0, 0.5, 0.9}) {
    const double sigma = 2.0;
    // exact standard error of the mean of AR(1) for n >> 1/(1-phi): sigma/sqrt(n) sqrt((1+phi)/(1-phi))
    const double exact = sigma / std::sqrt(static_cast<double>(n)) * std::sqrt((1 + phi) / (1 - phi));
    double sum_ratio = 0.0;
    const int seeds = 20;
    for (int s = 0; s < seeds; ++s) {
      const BlockAverage b = block_average(ar1(phi, sigma, n, 10u + static_cast<unsigned>(s)));
      sum_ratio += b.se / exact;
      EXPECT_NEAR(b.mean, 3.0, 4.0 * exact);
      EXPECT_NEAR(b.se_uncorrelated, sigma / std::sqrt(static_cast<double>(n)), 0.05 * sigma / std::sqrt(static_cast<double>(n)));
    }
    EXPECT_NEAR(sum_ratio / seeds, 1.0, 0.15) << "phi " << phi;
  }
  // phi = 0.9: correlation makes the naive error ~4.4 times too small
  const BlockAverage b = block_average(ar1(0.9, 1.0, n, 3));
  EXPECT_GT(b.se / b.se_uncorrelated, 3.3);
  EXPECT_LT(b.se / b.se_uncorrelated, 5.5);
  EXPECT_NEAR(b.n_effective, static_cast<double>(n) / 19.0, static_cast<double>(n) / 19.0 * 0.4);
}

TEST(BlockAverage, RejectsShortOrNonFinite) {
  EXPECT_THROW(block_average({1, 2, 3}), ws::InputError);
  std::vector<double> x(64, 1.0);
  x[3] = std::nan("");
  EXPECT_THROW(block_average(x), ws::InputError);
}
