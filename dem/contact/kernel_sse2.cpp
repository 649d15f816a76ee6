// SPDX-License-Identifier: GPL-3.0-or-later
// The lane kernel on 2 lanes, compiled for SSE2 (dem/CMakeLists.txt; dispatch.hpp).
#include "dem/contact/kernel.hpp"

using ws::dem::simd::PairArrays;
WS_DEM_LANE_KERNELS(2);
