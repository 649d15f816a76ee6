# SPDX-License-Identifier: GPL-3.0-or-later
file(GLOB_RECURSE ws_calibrate_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER ws_calibrate_sources EXCLUDE REGEX ".*/main\\.cpp$")
add_library(ws_calibrate STATIC ${ws_calibrate_sources})
target_link_libraries(ws_calibrate PUBLIC ws_common ws_physics Ceres::ceres nlohmann_json::nlohmann_json GSL::gsl)

add_executable(wetshear-calibrate main.cpp)
target_link_libraries(wetshear-calibrate PRIVATE ws_calibrate CLI11::CLI11)
