// SPDX-License-Identifier: GPL-3.0-or-later
#include "calibrate/yield_fit.hpp"

#include <fmt/format.h>

#include "common/error.hpp"

namespace ws::calib {

YieldFit fit_yield(const std::vector<double>& p_star, const std::vector<double>& tau_star, double p_min,
                   const LossSpec& loss) {
  if (p_star.size() != tau_star.size()) throw std::logic_error("fit_yield: P* and tau* differ in length");
  require_finite("yield law (E8): band pressure P*", p_star);
  require_finite("yield law (E8): band shear stress tau*", tau_star);
  std::vector<double> x, y;
  for (std::size_t i = 0; i < p_star.size(); ++i)
    if (p_star[i] > p_min) {
      x.push_back(p_star[i]);
      y.push_back(tau_star[i]);
    }
  const std::string what = fmt::format("yield law (E8) on {} band points with P* > {:g}", x.size(), p_min);
  if (x.size() >= 2) {
    bool all_equal = true;
    for (double v : x) all_equal = all_equal && v == x.front();
    if (all_equal) throw InputError(fmt::format("{}: degenerate x: all P* equal ({:g})", what, x.front()));
  }
  YieldFit r;
  r.p_min = p_min;
  // E8 (docs/physics.md): tau* = mu P* + c*
  r.fit = fit_line(what, "mu", "c", x, y, {}, loss);
  r.mu = r.fit["mu"].value;
  r.mu_se = r.fit["mu"].se;
  r.c = r.fit["c"].value;
  r.c_se = r.fit["c"].se;
  return r;
}

}  // namespace ws::calib
