# SPDX-License-Identifier: GPL-3.0-or-later
file(GLOB_RECURSE ws_continuum_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER ws_continuum_sources EXCLUDE REGEX ".*/main\\.cpp$")
add_library(ws_continuum STATIC ${ws_continuum_sources})
target_link_libraries(ws_continuum PUBLIC ws_common ws_physics nlohmann_json::nlohmann_json GSL::gsl
  SUNDIALS::cvode_shared SUNDIALS::kinsol_shared SUNDIALS::nvecserial_shared
  SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared)

add_executable(wetshear-continuum main.cpp)
target_link_libraries(wetshear-continuum PRIVATE ws_continuum CLI11::CLI11)
