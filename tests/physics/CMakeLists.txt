# SPDX-License-Identifier: GPL-3.0-or-later
# The physics core alone (ws_physics links nothing: no HDF5, no OpenMP).
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
ws_add_tests(test_physics ws_physics unit ${sources})
