// SPDX-License-Identifier: GPL-3.0-or-later
#include "continuum/band_solver.hpp"

#include <fmt/format.h>
#include <gsl/gsl_errno.h>
#include <gsl/gsl_integration.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <optional>

#include "continuum/sundials.hpp"

namespace ws::continuum {

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;
/// The band may not turn horizontal: |w| = |sin(angle to vertical)| stays below this.
constexpr double kMaxSine = 1.0 - 1e-7;

/// One shot from the free surface (zeta = 0) down to the bottom (zeta = H).
struct Shot {
  bool ok = false;
  double r_bottom = 0.0;  ///< r at z = 0 [m]
  double torque = 0.0;    ///< T[r] [N m]
  std::string why;        ///< reason when !ok
};

/// Owns the CVODE problem y = (r, w, T)(zeta) (see band_solver.hpp).
class Shooter {
 public:
  Shooter(const YieldProfile& yield, const CellGeometry& geometry, const BandOptions& options)
      : yield_(yield), geometry_(geometry), y_(3, ctx_), atol_(3, ctx_), cvode_(ctx_), ls_(y_, 3, ctx_) {
    zeta0_ = 1e-10 * yield_.H();
    if (!(yield_.tau_depth(zeta0_) > 0.0))
      throw InputError("yield stress vanishes at the free surface over a finite depth: the band is undetermined there");
    const double torque_scale = kTwoPi * yield_.tau_max() * geometry_.R_s * geometry_.R_s * yield_.H();
    atol_[0] = 1e-3 * options.rtol * geometry_.R_s;
    atol_[1] = 1e-3 * options.rtol;
    atol_[2] = 1e-3 * options.rtol * torque_scale;
    set_initial(geometry_.R_s);
    void* mem = cvode_.get();
    sun::check(CVodeInit(mem, &Shooter::rhs, std::log(zeta0_), y_.get()), "CVodeInit");
    sun::check(CVodeSVtolerances(mem, options.rtol, atol_.get()), "CVodeSVtolerances");
    sun::check(CVodeSetUserData(mem, this), "CVodeSetUserData");
    sun::check(CVodeSetLinearSolver(mem, ls_.solver(), ls_.matrix()), "CVodeSetLinearSolver");
    sun::check(CVodeSetMaxNumSteps(mem, 200000), "CVodeSetMaxNumSteps");
    sun::check(CVodeRootInit(mem, 1, &Shooter::roots), "CVodeRootInit");
  }

  /// Integrate for surface radius r_c; when out is given, record the profile at n_out heights.
  Shot shoot(double r_c, std::vector<BandPoint>* out = nullptr, int n_out = 0) {
    Shot shot;
    if (!(r_c > 0.0)) {
      shot.why = "surface radius must be positive";
      return shot;
    }
    set_initial(r_c);
    void* mem = cvode_.get();
    sun::check(CVodeReInit(mem, std::log(zeta0_), y_.get()), "CVodeReInit");
    sun::check(CVodeSetStopTime(mem, std::log(yield_.H())), "CVodeSetStopTime");
    const double H = yield_.H();
    std::vector<double> stops;
    if (out != nullptr) {
      out->clear();
      out->push_back(point(0.0, r_c, 0.0));  // zeta = 0: r = r_c, w = 0 (boundary condition)
      for (int k = 1; k < n_out; ++k) stops.push_back(H * k / (n_out - 1));
    } else {
      stops.push_back(H);
    }
    double t = std::log(zeta0_);
    for (double stop : stops) {
      const int flag = CVode(mem, std::log(stop), y_.get(), &t, CV_NORMAL);
      t = stop;  // depth reached
      if (flag == CV_ROOT_RETURN) {
        shot.why = fmt::format("the band turns horizontal above z = {:.6g} m, at r = {:.6g} m", H - stop, y_[0]);
        return shot;
      }
      if (flag < 0) {
        shot.why = fmt::format("CVODE failed before depth {:.6g} m: {}", stop, cvode_.last_message());
        return shot;
      }
      if (out != nullptr) out->push_back(point(t, y_[0], y_[1]));
    }
    shot.ok = true;
    shot.r_bottom = y_[0];
    shot.torque = y_[2];
    if (out != nullptr) std::reverse(out->begin(), out->end());  // ascending z
    return shot;
  }

  double zeta0() const { return zeta0_; }

 private:
  BandPoint point(double zeta, double r, double w) const {
    const double H = yield_.H();
    return {H - zeta, r, -w / std::sqrt(1.0 - w * w), yield_.pressure_depth(zeta), yield_.tau_depth(zeta)};
  }

  /// Series start at zeta0 (regular solution of the singular point when tau(H) = 0):
  /// d(tau w)/dzeta = 2 tau / r_c + O(w^2)  =>  w(zeta0) = 2 int_0^zeta0 tau / (tau(zeta0) r_c).
  void set_initial(double r_c) {
    const double integral = yield_.tau_integral_depth(zeta0_);
    const double w0 = 2.0 * integral / (yield_.tau_depth(zeta0_) * r_c);
    y_[0] = r_c + 0.5 * zeta0_ * w0;
    y_[1] = w0;
    y_[2] = kTwoPi * integral * r_c * r_c;
  }

  /// Right-hand side in the log-depth s = ln(zeta): d/ds = zeta d/dzeta turns the singular
  /// term (tau_zeta / tau) w ~ w / zeta of the dry surface into a regular decay.
  static int rhs(double s, N_Vector y, N_Vector ydot, void* data) {
    const auto& self = *static_cast<const Shooter*>(data);
    const double* v = N_VGetArrayPointer_Serial(y);
    double* d = N_VGetArrayPointer_Serial(ydot);
    const double r = v[0], w = v[1];
    if (!(r > 0.0) || !(std::abs(w) < 1.0)) return 1;  // recoverable: CVODE retries a smaller step
    const double zeta = std::exp(s);
    const double cosine = std::sqrt(1.0 - w * w);
    const double tau = self.yield_.tau_depth(zeta);
    d[0] = zeta * w / cosine;                                                              // r_zeta
    d[1] = zeta * (2.0 / r * cosine) - zeta * self.yield_.dtau_depth(zeta) / tau * w;      // Euler-Lagrange
    d[2] = zeta * kTwoPi * tau * r * r / cosine;                                           // torque density
    return 0;
  }

  static int roots(double, N_Vector y, double* g, void*) {
    g[0] = kMaxSine - std::abs(N_VGetArrayPointer_Serial(y)[1]);
    return 0;
  }

  const YieldProfile& yield_;
  const CellGeometry& geometry_;
  sun::Context ctx_;
  sun::Vector y_, atol_;
  sun::Cvode cvode_;
  sun::DenseLinearSolver ls_;
  double zeta0_ = 0.0;
};

/// KINSOL on the scalar shooting residual F(u) = (r(0; u R_s) - R_s) / R_s.
class ShootingNewton {
 public:
  ShootingNewton(Shooter& shooter, double R_s, const BandOptions& options)
      : shooter_(shooter), R_s_(R_s), u_(1, ctx_), scale_(1, ctx_), kinsol_(ctx_), ls_(u_, 1, ctx_) {
    scale_[0] = 1.0;
    void* mem = kinsol_.get();
    sun::check(KINInit(mem, &ShootingNewton::residual, u_.get()), "KINInit");
    sun::check(KINSetUserData(mem, this), "KINSetUserData");
    sun::check(KINSetLinearSolver(mem, ls_.solver(), ls_.matrix()), "KINSetLinearSolver");
    sun::check(KINSetFuncNormTol(mem, options.newton_tol), "KINSetFuncNormTol");
    sun::check(KINSetScaledStepTol(mem, 1e-3 * options.newton_tol), "KINSetScaledStepTol");
    sun::check(KINSetMaxSetupCalls(mem, 1), "KINSetMaxSetupCalls");  // exact Newton: new Jacobian each step
    sun::check(KINSetNumMaxIters(mem, 60), "KINSetNumMaxIters");
    // The residual carries the integration error ~ rtol; the difference-quotient
    // Jacobian increment is sqrt of this.
    sun::check(KINSetRelErrFunc(mem, 100.0 * options.rtol), "KINSetRelErrFunc");
  }

  /// Newton from r_guess; returns the root or nullopt with the reason in why.
  std::optional<double> solve(double r_guess, std::string& why, long& iterations) {
    u_[0] = r_guess / R_s_;
    const int flag = KINSol(kinsol_.get(), u_.get(), KIN_LINESEARCH, scale_.get(), scale_.get());
    if (flag < 0) {
      why = fmt::format("KINSOL flag {}: {}", flag, kinsol_.last_message());
      return std::nullopt;
    }
    sun::check(KINGetNumNonlinSolvIters(kinsol_.get(), &iterations), "KINGetNumNonlinSolvIters");
    return u_[0] * R_s_;
  }

 private:
  static int residual(N_Vector u, N_Vector f, void* data) {
    auto& self = *static_cast<ShootingNewton*>(data);
    const Shot shot = self.shooter_.shoot(N_VGetArrayPointer_Serial(u)[0] * self.R_s_);
    if (!shot.ok) return 1;  // recoverable: the line search shortens the step
    N_VGetArrayPointer_Serial(f)[0] = (shot.r_bottom - self.R_s_) / self.R_s_;
    return 0;
  }

  Shooter& shooter_;
  double R_s_;
  sun::Context ctx_;
  sun::Vector u_, scale_;
  sun::Kinsol kinsol_;
  sun::DenseLinearSolver ls_;
};

/// Brackets [a, b] of surface radii where r(0) - R_s changes sign, scanning (lo, hi].
std::vector<std::pair<double, double>> brackets(Shooter& shooter, double R_s, double lo, double hi, int n) {
  std::vector<std::pair<double, double>> out;
  std::optional<std::pair<double, double>> prev;  // (r_c, F)
  for (int k = 1; k <= n; ++k) {
    const double r_c = lo + (hi - lo) * k / n;
    const Shot shot = shooter.shoot(r_c);
    if (!shot.ok) {
      prev.reset();
      continue;
    }
    const double F = shot.r_bottom - R_s;
    if (prev && (prev->second < 0.0) != (F < 0.0)) out.emplace_back(prev->first, r_c);
    prev = std::make_pair(r_c, F);
  }
  return out;
}

struct Root {
  double r_c = 0.0;
  double torque = 0.0;
  long iterations = 0;
  bool bisected = false;  ///< Newton stalled; the root is the bisected bracket's midpoint
};

/// Halve the bracket [a, b] of a sign change of r(0) - R_s up to `steps` times, or until it is
/// no wider than `width`; false when a trial shot fails (why: its reason; the bracket is then
/// the last one whose ends integrated).
bool bisect(Shooter& shooter, double R_s, double& a, double& b, int steps, double width, std::string* why = nullptr) {
  double Fa = shooter.shoot(a).r_bottom - R_s;
  for (int k = 0; k < steps && b - a > width; ++k) {
    const double m = 0.5 * (a + b);
    const Shot s = shooter.shoot(m);
    if (!s.ok) {
      if (why) *why = fmt::format("the shot from r = {:.9g} m failed: {}", m, s.why);
      return false;
    }
    const double Fm = s.r_bottom - R_s;
    if ((Fm < 0.0) == (Fa < 0.0)) {
      a = m;
      Fa = Fm;
    } else {
      b = m;
    }
  }
  return true;
}

/// Tighten a bracket by bisection, then converge with KINSOL (Newton) from its midpoint. Where
/// Newton stalls (KINSOL's line search finds no better iterate: a measured, tabulated pressure
/// makes the residual rough at the integration's tolerance), the bracket still holds the root:
/// it is bisected on to Newton's own tolerance, newton_tol R_s.
Root refine(Shooter& shooter, ShootingNewton& newton, double R_s, double a, double b, double tol) {
  bisect(shooter, R_s, a, b, 12, 0.0);
  std::string why;
  Root root;
  auto r = newton.solve(0.5 * (a + b), why, root.iterations);
  if (!r) {
    double lo = a, hi = b;
    std::string bwhy = "the bracket did not shrink to newton_tol";
    if (!bisect(shooter, R_s, lo, hi, 200, tol * R_s, &bwhy) || hi - lo > tol * R_s)
      throw NumericalError(fmt::format("band solver: Newton (KINSOL) on the shooting residual failed ({}), and so "
                                       "did bisecting its bracket [{:.9g}, {:.9g}] m: {}", why, lo, hi, bwhy));
    r = 0.5 * (lo + hi);
    root.iterations = 0;
    root.bisected = true;
  }
  const double width = b - a;
  if (*r < a - width || *r > b + width)
    throw NumericalError(fmt::format("band solver: Newton left the bracket [{:.9g}, {:.9g}] m (got {:.9g} m)", a, b, *r));
  root.r_c = *r;
  const Shot s = shooter.shoot(*r);
  if (!s.ok) throw NumericalError("band solver: the converged surface fails to integrate: " + s.why);
  root.torque = s.torque;
  return root;
}

double simpson(const std::vector<double>& x, const std::vector<double>& f) {
  const std::size_t n = x.size() - 1;  // even number of equal intervals
  const double h = (x.back() - x.front()) / static_cast<double>(n);
  double s = f.front() + f.back();
  for (std::size_t k = 1; k < n; ++k) s += (k % 2 == 1 ? 4.0 : 2.0) * f[k];
  return s * h / 3.0;
}

/// gsl_integration_qag on [a, b] of a callable; throws NumericalError on failure.
template <class F>
double integrate(F f, double a, double b) {
  struct Ctx {
    F* f;
  } ctx{&f};
  gsl_function gf{[](double x, void* p) { return (*static_cast<Ctx*>(p)->f)(x); }, &ctx};
  std::unique_ptr<gsl_integration_workspace, decltype(&gsl_integration_workspace_free)> ws(
      gsl_integration_workspace_alloc(1000), &gsl_integration_workspace_free);
  double result = 0.0, err = 0.0;
  gsl_error_handler_t* old = gsl_set_error_handler_off();
  const int status = gsl_integration_qag(&gf, a, b, 0.0, 1e-13, 1000, GSL_INTEG_GAUSS61, ws.get(), &result, &err);
  gsl_set_error_handler(old);
  if (status != GSL_SUCCESS) throw NumericalError(fmt::format("GSL quadrature failed: {}", gsl_strerror(status)));
  return result;
}

/// int_1^X g(x) dx / sqrt(x^4 - 1) with x = 1 + t^2 (removes the endpoint singularity).
template <class G>
double beltrami_integral(G g, double X) {
  return integrate([&](double t) {
    const double x = 1.0 + t * t;
    return 2.0 * g(x) / std::sqrt((x + 1.0) * (x * x + 1.0));
  }, 0.0, std::sqrt(X - 1.0));
}

/// The a-posteriori checks of a converged band (against exact or independent results).
void check_solution(BandSolution& sol, const YieldProfile& yield, const CellGeometry& geometry,
                    const BandOptions& options) {
  const auto& p = sol.profile;
  sol.bc_residual = std::abs(p.front().r - geometry.R_s) / geometry.R_s;
  // First integral of E-L: tau r^2 w |_{zeta=H} = int_0^H 2 tau r / sqrt(1 - w^2) dzeta (zero at the surface
  // by the natural boundary condition). w = -r'/sqrt(1+r'^2), 1/sqrt(1-w^2) = sqrt(1+r'^2).
  std::vector<double> zeta, f;
  for (auto it = p.rbegin(); it != p.rend(); ++it) {
    zeta.push_back(yield.H() - it->z);
    f.push_back(2.0 * it->tau * it->r * std::sqrt(1.0 + it->drdz * it->drdz));
  }
  const auto& bottom = p.front();
  const double w_bottom = -bottom.drdz / std::sqrt(1.0 + bottom.drdz * bottom.drdz);
  const double lhs = bottom.tau * bottom.r * bottom.r * w_bottom;
  const double rhs = simpson(zeta, f);
  sol.integral_residual = std::abs(lhs - rhs) / std::abs(rhs);
  const double tol_integral = std::max(options.check_tol, 1e3 * options.rtol);
  if (!(sol.bc_residual <= options.check_tol) || !(sol.integral_residual <= tol_integral))
    throw NumericalError(fmt::format(
        "band solver: a-posteriori check failed: |r(0) - R_s|/R_s = {:.3g}, first-integral residual {:.3g}",
        sol.bc_residual, sol.integral_residual));
  // Uniform yield stress: exact solution (Beltrami invariant and surface radius).
  if (yield.mu() * (yield.tau_max() - yield.c()) <= 0.0 || yield.tau_max() <= yield.c() * (1.0 + 1e-14)) {
    const double rc2 = sol.r_surface * sol.r_surface;
    double invariant = 0.0;
    for (const auto& q : p) invariant = std::max(invariant, std::abs(q.r * q.r / std::sqrt(1.0 + q.drdz * q.drdz) - rc2) / rc2);
    const double exact = uniform_band_surface_radius(geometry.R_s, yield.H());
    sol.exact_residual = std::max(invariant, std::abs(sol.r_surface - exact) / geometry.R_s);
    if (!(sol.exact_residual <= std::max(options.check_tol, 1e3 * options.rtol)))
      throw NumericalError(fmt::format("band solver: uniform-stress band differs from the exact solution by {:.3g}",
                                       sol.exact_residual));
  }
}

}  // namespace

double uniform_band_surface_radius(double R_s, double H) {
  // G(r_c) = r_c int_1^{R_s/r_c} dx/sqrt(x^4-1) - H: negative at r_c = R_s; the larger root is the minimum.
  const auto G = [&](double r_c) { return r_c * beltrami_integral([](double) { return 1.0; }, R_s / r_c) - H; };
  double hi = R_s, lo = R_s;
  bool found = false;
  for (int k = 1; k <= 400 && !found; ++k) {
    hi = lo;
    lo = R_s * (1.0 - k / 400.0 * 0.999);
    found = G(lo) > 0.0;
  }
  if (!found) throw NoBandSurface(fmt::format("uniform yield stress: no band reaches the surface for H/R_s = {:.4g}", H / R_s));
  for (int k = 0; k < 200 && hi - lo > 1e-15 * R_s; ++k) {
    const double m = 0.5 * (lo + hi);
    (G(m) > 0.0 ? lo : hi) = m;
  }
  return 0.5 * (lo + hi);
}

double uniform_band_torque(double R_s, double r_c, double tau) {
  // T = 2 pi tau r_c^3 int_1^{R_s/r_c} x^4 / sqrt(x^4 - 1) dx
  return kTwoPi * tau * r_c * r_c * r_c * beltrami_integral([](double x) { return x * x * x * x; }, R_s / r_c);
}

double shoot_bottom_radius(const YieldProfile& yield, const CellGeometry& geometry, const BandOptions& options,
                           double r_surface) {
  Shooter shooter(yield, geometry, options);
  const Shot s = shooter.shoot(r_surface);
  if (!s.ok) throw NumericalError("shot failed: " + s.why);
  return s.r_bottom;
}

BandSolution solve_band(const YieldProfile& yield, const CellGeometry& geometry, const BandOptions& options) {
  validate(geometry);
  if (std::abs(yield.H() - geometry.H) > 1e-12 * geometry.H)
    throw InputError(fmt::format("band solver: pressure profile height {} m differs from the fill height {} m",
                                 yield.H(), geometry.H));
  if (options.n_out < 3 || options.n_out % 2 == 0) throw InputError("band solver: n_out must be odd and >= 3");
  Shooter shooter(yield, geometry, options);
  ShootingNewton newton(shooter, geometry.R_s, options);
  const double R_s = geometry.R_s;
  const double lo = std::max(geometry.R_i, 1e-3 * R_s);
  const auto found = brackets(shooter, R_s, lo, R_s, options.n_scan);
  if (found.empty()) {
    const auto inside = geometry.R_i > 1e-3 * R_s ? brackets(shooter, R_s, 1e-3 * R_s, geometry.R_i, options.n_scan)
                                                   : std::vector<std::pair<double, double>>{};
    const double aspect = geometry.H / R_s;
    if (!inside.empty())
      throw BandHitsInnerCylinder(fmt::format(
          "band solver: the minimum-torque surface from the split at R_s = {} m would reach the free surface at "
          "r = {:.4g} m, inside the inner cylinder (R_i = {} m): the band hits the inner cylinder (H = {} m, H/R_s = {:.4g})",
          R_s, inside.back().second, geometry.R_i, geometry.H, aspect));
    throw NoBandSurface(fmt::format(
        "band solver: no stationary band surface from the split at R_s = {} m reaches the free surface at "
        "H = {} m (H/R_s = {:.4g}): the minimum-torque surface closes below the surface or runs into the inner cylinder",
        R_s, geometry.H, aspect));
  }
  std::vector<Root> roots;
  for (const auto& [a, b] : found) roots.push_back(refine(shooter, newton, R_s, a, b, options.newton_tol));
  std::sort(roots.begin(), roots.end(), [](const Root& x, const Root& y) { return x.torque < y.torque; });

  BandSolution sol;
  sol.n_stationary = static_cast<int>(roots.size());
  sol.r_surface = roots.front().r_c;
  sol.newton_iterations = roots.front().iterations;
  sol.bisected = roots.front().bisected;
  if (roots.size() > 1) {
    sol.other_r_surface = roots[1].r_c;
    sol.other_torque = roots[1].torque;
  }
  const Shot shot = shooter.shoot(sol.r_surface, &sol.profile, options.n_out);
  if (!shot.ok) throw NumericalError("band solver: final integration failed: " + shot.why);
  sol.torque = shot.torque;
  check_solution(sol, yield, geometry, options);
  return sol;
}

BandMoments band_moments(const BandSolution& band) {
  const auto& q = band.profile;
  if (q.size() < 3 || q.size() % 2 == 0) throw NumericalError("band_moments: the profile needs an odd number (>= 3) of points");
  std::vector<double> z(q.size()), a(q.size()), b(q.size());
  for (std::size_t k = 0; k < q.size(); ++k) {
    z[k] = q[k].z;
    a[k] = 2.0 * std::numbers::pi * q[k].r * q[k].r * std::sqrt(1.0 + q[k].drdz * q[k].drdz);
    b[k] = q[k].P * a[k];
  }
  return {simpson(z, a), simpson(z, b)};
}

}  // namespace ws::continuum
