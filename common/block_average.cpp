// SPDX-License-Identifier: GPL-3.0-or-later
#include "common/block_average.hpp"

#include <fmt/format.h>

#include <cmath>

#include "common/error.hpp"

namespace ws {

BlockAverage block_average(const std::vector<double>& x, std::size_t min_blocks) {
  if (x.size() < 8) throw InputError(fmt::format("block average: {} samples, need at least 8", x.size()));
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i])) throw InputError(fmt::format("block average: value {} is not finite ({})", i, x[i]));
  BlockAverage r;
  r.n = x.size();
  double s = 0.0;
  for (double v : x) s += v;
  r.mean = s / static_cast<double>(r.n);

  std::vector<double> b = x;
  std::size_t size = 1;
  while (b.size() >= std::max<std::size_t>(min_blocks, 2)) {
    const std::size_t m = b.size();
    double bm = 0.0;
    for (double v : b) bm += v;
    bm /= static_cast<double>(m);
    double var = 0.0;
    for (double v : b) var += (v - bm) * (v - bm);
    var /= static_cast<double>(m - 1);
    BlockLevel L;
    L.block_size = size;
    L.n_blocks = m;
    L.se = std::sqrt(var / static_cast<double>(m));
    L.se_err = L.se / std::sqrt(2.0 * static_cast<double>(m - 1));
    r.levels.push_back(L);
    std::vector<double> next(m / 2);  // a trailing odd sample is dropped at this level
    for (std::size_t i = 0; i < next.size(); ++i) next[i] = 0.5 * (b[2 * i] + b[2 * i + 1]);
    b.swap(next);
    size *= 2;
  }
  r.se_uncorrelated = r.levels.front().se;
  // Plateau: the first level from which no coarser level is significantly larger
  // (beyond the two levels' combined uncertainty).
  r.plateau_found = false;
  for (std::size_t k = 0; k < r.levels.size() && !r.plateau_found; ++k) {
    bool flat = true;
    for (std::size_t j = k + 1; j < r.levels.size(); ++j)
      flat = flat && r.levels[j].se <= r.levels[k].se + r.levels[k].se_err + r.levels[j].se_err;
    if (flat && k + 1 < r.levels.size()) {
      r.plateau_level = k;
      r.plateau_found = true;
    }
  }
  if (!r.plateau_found) r.plateau_level = r.levels.size() - 1;
  r.se = r.levels[r.plateau_level].se;
  r.n_effective = r.se > 0.0 ? static_cast<double>(r.n) * std::pow(r.se_uncorrelated / r.se, 2) : static_cast<double>(r.n);
  return r;
}

}  // namespace ws
