// SPDX-License-Identifier: GPL-3.0-or-later
// docs/physics.md §5.4 equivalence against an independent GSL quadrature of (E5).
#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <sstream>

#include "calibrate/equivalence.hpp"
#include "common/error.hpp"
#include "stats.hpp"

using namespace ws::calib;

namespace {

/// RAII for the GSL workspace.
struct Workspace {
  std::unique_ptr<gsl_integration_workspace, decltype(&gsl_integration_workspace_free)> w{
      gsl_integration_workspace_alloc(1000), &gsl_integration_workspace_free};
};

struct Bridge {
  double r, vb, f0;
};

/// E5 written out here independently of dem/contact/adhesion.hpp.
double willett(double s, void* p) {
  const auto* b = static_cast<const Bridge*>(p);
  const double sb = s * std::sqrt(b->r / b->vb);
  return b->f0 / (1.0 + 1.05 * sb + 2.5 * sb * sb);
}

double quadrature_energy(double d, double gamma, double theta, double vb) {
  Bridge b{0.5 * d, vb, std::numbers::pi * d * gamma * std::cos(theta)};
  const double sc = (1.0 + 0.5 * theta) * std::cbrt(vb);
  Workspace ws;
  gsl_function F{&willett, &b};
  double result = 0, err = 0;
  const int status = gsl_integration_qag(&F, 0.0, sc, 0.0, 1e-12, 1000, GSL_INTEG_GAUSS61, ws.w.get(), &result, &err);
  if (status != GSL_SUCCESS) throw std::runtime_error(gsl_strerror(status));
  return result;
}

}  // namespace

TEST(Equivalence, AgreesWithQuadratureOfWillettForce) {
  const ws::Scales sc;  // d_p = 2.2 mm, rho = 2000
  const double theta = 20.0 * std::numbers::pi / 180.0;
  for (double gamma : {0.02, 0.06, 1.0})
    for (double vb_nl : {1.0, 4.2, 14.0, 200.0, 1000.0}) {
      const double vb = vb_nl * ws::kNanolitre;
      const Equivalence e = equivalence(gamma, theta, vb, sc);
      const double E = quadrature_energy(sc.d_p, gamma, theta, vb);
      EXPECT_NEAR(e.energy, E, 1e-6 * E) << gamma << " " << vb_nl;
      EXPECT_NEAR(e.energy_star, E / (sc.force() * sc.d_p), 1e-6 * e.energy_star);
      const double fmax = std::numbers::pi * sc.d_p * gamma * std::cos(theta);
      const double scd = (1.0 + 0.5 * theta) * std::cbrt(vb);
      EXPECT_NEAR(e.sc_star, scd / sc.d_p, 1e-12);
      EXPECT_NEAR(e.kc_equal_distance, fmax / scd, 1e-9 * fmax / scd);
      EXPECT_NEAR(e.kc_equal_energy, fmax * fmax / (2.0 * E), 1e-6 * fmax * fmax / (2.0 * E));
      // Willett's force decays faster than the linear law's: E < f_max S_c / 2, so equal energy
      // needs a stiffer linear spring than equal distance.
      EXPECT_GT(e.kc_equal_energy / e.kc_equal_distance, 1.0);
      EXPECT_LT(e.kc_equal_energy / e.kc_equal_distance, 5.0);
    }
}

TEST(Equivalence, ReferenceNumbers) {
  // §11: gamma = 0.020 N/m gives f_max = 1.30e-4 N = 1.19 f_g.
  const ws::Scales sc;
  const Equivalence e = equivalence(0.02, 20.0 * std::numbers::pi / 180.0, 14e-12, sc);
  EXPECT_NEAR(e.f_max, 1.2989e-4, 1e-7);
  EXPECT_NEAR(e.f_max / sc.force(), 1.19, 0.005);
  EXPECT_NEAR(e.sc_star, 1.174533 * std::cbrt(14e-12) / 2.2e-3, 1e-6);
}

TEST(Equivalence, CsvHasInfForZeroVolume) {
  const std::string csv = equivalence_csv(0.02, 20.0 * std::numbers::pi / 180.0, {0.0, 14.0}, ws::Scales{});
  const auto rows = test::lines(csv);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0], "vb_nl,sc_star,kc_equal_distance,kc_equal_energy,energy_star");
  EXPECT_EQ(rows[1], "0,0,inf,inf,0");
  const std::string& fourteen = rows[2];
  EXPECT_EQ(fourteen.substr(0, 3), "14,");
  EXPECT_THROW(equivalence(-0.1, 0.3, 1e-12, ws::Scales{}), ws::InputError);
}
