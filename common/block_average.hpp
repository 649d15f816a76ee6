// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Mean of a correlated time series with its standard error by block averaging
// (Flyvbjerg & Petersen, J. Chem. Phys. 91, 461 (1989)): the series is halved
// repeatedly into blocks of 2^k samples; the naive standard error of the block
// means grows with k until the blocks are longer than the correlation time and
// then stays on a plateau, which is the standard error of the mean (docs/physics.md E41).
// In common/: the calibration (torques) and the shear box (its steady means) both use it.
#include <cstddef>
#include <vector>

namespace ws {

struct BlockLevel {
  std::size_t block_size = 0, n_blocks = 0;
  double se = 0.0;      ///< naive standard error of the mean at this level
  double se_err = 0.0;  ///< its own uncertainty, se / sqrt(2 (n_blocks - 1))
};

struct BlockAverage {
  double mean = 0.0;
  double se = 0.0;             ///< standard error of the mean (plateau)
  double se_uncorrelated = 0;  ///< naive sigma / sqrt(n)
  std::size_t n = 0;
  std::size_t plateau_level = 0;
  double n_effective = 0.0;    ///< n * (se_uncorrelated / se)^2
  bool plateau_found = true;   ///< false: the largest usable level was taken (series too short)
  std::vector<BlockLevel> levels;
};

/// Throws InputError for fewer than 8 samples or non-finite values.
/// min_blocks: the coarsest level considered keeps at least this many blocks.
BlockAverage block_average(const std::vector<double>& x, std::size_t min_blocks = 16);

}  // namespace ws
