// SPDX-License-Identifier: GPL-3.0-or-later
#include "continuum/density_profile.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "common/error.hpp"
#include "common/h5.hpp"

namespace ws::continuum {

DensityColumn read_density_column(const std::filesystem::path& run_file) {
  const h5::Reader reader(run_file);
  if (!reader.root().has("fields")) throw InputError(fmt::format("{}: no /fields group", run_file.string()));
  const h5::Group fields = reader.root().open_group("fields");
  std::vector<std::size_t> dims;
  const auto rho = fields.read("density", &dims);
  const auto r = fields.read("r");
  DensityColumn col;
  col.z = fields.read("z");
  if (dims.size() != 2 || dims[0] != r.size() || dims[1] != col.z.size())
    throw InputError(fmt::format("{}: /fields/density must have shape (nr, nz) = ({}, {})", run_file.string(),
                                 r.size(), col.z.size()));
  for (std::size_t k = 0; k < rho.size(); ++k)  // a NaN would be skipped by the averaging below, silently
    if (!std::isfinite(rho[k]))
      throw InputError(fmt::format("{}: /fields/density has the non-finite value {} at node {} (r index {}, z index {}); "
                                   "the profile cannot be used", run_file.string(), rho[k], k, k / col.z.size(),
                                   k % col.z.size()));
  const double rho_max = *std::max_element(rho.begin(), rho.end());
  if (!(rho_max > 0.0)) throw InputError(fmt::format("{}: /fields/density is zero everywhere", run_file.string()));
  col.rho.assign(col.z.size(), 0.0);
  for (std::size_t j = 0; j < col.z.size(); ++j) {
    double s = 0.0;
    int n = 0;
    for (std::size_t i = 0; i < r.size(); ++i) {
      const double v = rho[i * col.z.size() + j];
      if (v > 0.05 * rho_max) {
        s += v;
        ++n;
      }
    }
    col.rho[j] = n > 0 ? s / n : 0.0;
  }
  return col;
}

YieldProfile measured_yield_profile(const DensityColumn& col, double H, double g, double mu, double c) {
  const std::size_t n = col.z.size();
  if (n < 2 || col.rho.size() != n) throw InputError("density profile: need >= 2 heights with one density each");
  for (std::size_t j = 1; j < n; ++j)
    if (!(col.z[j] > col.z[j - 1])) throw InputError("density profile: heights must increase strictly");
  // Cumulative weight from the top of the column down: W_j = int_{z_j}^{z_top} rho dz.
  std::vector<double> W(n, 0.0);
  for (std::size_t j = n - 1; j-- > 0;)
    W[j] = W[j + 1] + 0.5 * (col.rho[j] + col.rho[j + 1]) * (col.z[j + 1] - col.z[j]);
  const auto weight_at = [&](double z) {  // linear in the cell, linear extrapolation outside
    std::size_t j = std::upper_bound(col.z.begin(), col.z.end(), z) - col.z.begin();
    j = std::clamp<std::size_t>(j, 1, n - 1);
    const double t = (z - col.z[j - 1]) / (col.z[j] - col.z[j - 1]);
    return std::max(0.0, W[j - 1] + t * (W[j] - W[j - 1]));
  };
  std::vector<double> zeta{0.0}, P{g * weight_at(H)};
  for (std::size_t j = n; j-- > 0;) {
    if (col.z[j] >= H || col.z[j] <= 0.0) continue;
    zeta.push_back(H - col.z[j]);
    P.push_back(g * W[j]);
  }
  zeta.push_back(H);
  P.push_back(g * weight_at(0.0));
  return YieldProfile::tabulated(std::move(zeta), std::move(P), mu, c);
}

}  // namespace ws::continuum
