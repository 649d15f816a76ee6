// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Independent reference for the band solver: direct minimisation of the finely
// discretised torque functional T[r] = 2 pi int_0^H tau(z) r^2 sqrt(1 + r'^2) dz
// (no Euler-Lagrange equation, no boundary condition at the surface imposed: the
// free end r_N is simply one more unknown). Nodes z_k = k h, r_0 = R_s fixed;
// segment k contributes tau(z_{k-1/2}) ((r_{k-1}+r_k)/2)^2 sqrt(h^2 + (r_k - r_{k-1})^2).
// Newton's method with the exact tridiagonal Hessian and a backtracking line search.
#include <cmath>
#include <functional>
#include <numbers>
#include <stdexcept>
#include <vector>

namespace ws::continuum::test {

struct DiscreteBand {
  std::vector<double> z, r;
  double torque = 0.0;
  int iterations = 0;
};

inline DiscreteBand minimise_discrete_band(const std::function<double(double)>& tau, double R_s, double H, int N,
                                           double r_guess_surface) {
  const double h = H / N;
  std::vector<double> tmid(N + 1, 0.0);  // tmid[k]: tau at the midpoint of segment k (k = 1..N)
  for (int k = 1; k <= N; ++k) tmid[k] = tau((k - 0.5) * h);
  DiscreteBand out;
  out.z.resize(N + 1);
  out.r.resize(N + 1);
  for (int k = 0; k <= N; ++k) {
    out.z[k] = k * h;
    const double s = out.z[k] / H;
    out.r[k] = R_s + (r_guess_surface - R_s) * s * (2.0 - s);  // r'(H) = 0 shape
  }
  const auto torque = [&](const std::vector<double>& r) {
    double t = 0.0;
    for (int k = 1; k <= N; ++k) {
      const double m = 0.5 * (r[k - 1] + r[k]), d = r[k] - r[k - 1];
      t += tmid[k] * m * m * std::sqrt(h * h + d * d);
    }
    return 2.0 * std::numbers::pi * t;
  };
  std::vector<double> g(N + 1), diag(N + 1), off(N + 1), step(N + 1);  // off[k]: H_{k-1,k}
  double T = torque(out.r);
  for (int it = 0; it < 200; ++it) {
    std::fill(g.begin(), g.end(), 0.0);
    std::fill(diag.begin(), diag.end(), 0.0);
    std::fill(off.begin(), off.end(), 0.0);
    for (int k = 1; k <= N; ++k) {
      const double a = out.r[k - 1], b = out.r[k];
      const double m = 0.5 * (a + b), d = b - a, L = std::sqrt(h * h + d * d), t = tmid[k];
      // g(m, d) = m^2 L(d); d/da = (1/2) d/dm - d/dd, d/db = (1/2) d/dm + d/dd
      const double gm = 2.0 * m * L, gd = m * m * d / L;
      const double gmm = 2.0 * L, gmd = 2.0 * m * d / L, gdd = m * m * h * h / (L * L * L);
      g[k - 1] += t * (0.5 * gm - gd);
      g[k] += t * (0.5 * gm + gd);
      diag[k - 1] += t * (0.25 * gmm - gmd + gdd);
      diag[k] += t * (0.25 * gmm + gmd + gdd);
      off[k] += t * (0.25 * gmm - gdd);
    }
    double gnorm = 0.0;
    for (int k = 1; k <= N; ++k) gnorm = std::max(gnorm, std::abs(g[k]));
    // Thomas algorithm on rows 1..N (r_0 fixed).
    std::vector<double> c(N + 1), e(N + 1);
    bool pd = true;
    for (int k = 1; k <= N; ++k) {
      const double piv = diag[k] - (k > 1 ? off[k] * c[k - 1] : 0.0);
      if (!(piv > 0.0)) pd = false;
      c[k] = (k < N ? off[k + 1] : 0.0) / piv;
      e[k] = (-g[k] - (k > 1 ? off[k] * e[k - 1] : 0.0)) / piv;
    }
    if (!pd) throw std::runtime_error("discrete band: Hessian not positive definite");
    step[N] = e[N];
    for (int k = N - 1; k >= 1; --k) step[k] = e[k] - c[k] * step[k + 1];
    double smax = 0.0;
    for (int k = 1; k <= N; ++k) smax = std::max(smax, std::abs(step[k]));
    out.iterations = it + 1;
    if (smax < 1e-15 * R_s) break;
    double lambda = 1.0;
    std::vector<double> trial(out.r);
    for (int ls = 0; ls < 40; ++ls, lambda *= 0.5) {
      for (int k = 1; k <= N; ++k) trial[k] = out.r[k] + lambda * step[k];
      const double Tt = torque(trial);
      if (Tt <= T + 1e-14 * std::abs(T)) {
        T = Tt;
        break;
      }
    }
    out.r = trial;
    if (smax < 1e-13 * R_s && gnorm < 1e-300) break;
  }
  out.torque = torque(out.r);
  return out;
}

}  // namespace ws::continuum::test
