// SPDX-License-Identifier: GPL-3.0-or-later
// The test law's lane kernel on 4 lanes (tests/dem/CMakeLists.txt: compiled as dem/contact/kernel_avx2.cpp is).
#include "dem/contact/kernel.hpp"
#include "new_law.hpp"

WS_DEM_LANE_KERNEL(ws::dem::test::PullContact, 4);
