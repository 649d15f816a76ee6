# SPDX-License-Identifier: GPL-3.0-or-later
file(GLOB_RECURSE ws_dem_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER ws_dem_sources EXCLUDE REGEX ".*/main\\.cpp$")
list(FILTER ws_dem_sources EXCLUDE REGEX ".*/dem/cg/.*")
add_subdirectory(cg)
add_library(ws_dem STATIC ${ws_dem_sources})
target_link_libraries(ws_dem PUBLIC ws_cg ws_common ws_physics OpenMP::OpenMP_CXX GSL::gsl)

add_executable(wetshear-dem main.cpp)
target_link_libraries(wetshear-dem PRIVATE ws_dem CLI11::CLI11)
target_compile_definitions(wetshear-dem PRIVATE WS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
