# SPDX-License-Identifier: GPL-3.0-or-later
# Coarse-graining (docs/physics.md §6): its own library so it depends on common/ and dem/vec3.hpp only.
file(GLOB ws_cg_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(ws_cg STATIC ${ws_cg_sources})
target_link_libraries(ws_cg PUBLIC ws_common)
