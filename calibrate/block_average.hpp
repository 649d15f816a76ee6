// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Block averaging (E41) lives in common/ (the shear box uses it too); the calibration's names.
#include "common/block_average.hpp"

namespace ws::calib {
using ws::block_average;
using ws::BlockAverage;
using ws::BlockLevel;
}  // namespace ws::calib
