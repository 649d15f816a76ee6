# SPDX-License-Identifier: GPL-3.0-or-later
# The physics core (docs/physics.md): pure formulas more than one stage uses. No HDF5, no
# OpenMP, no other library: every stage links it, and it links nothing.
add_library(ws_physics STATIC physics/torque.cpp)
target_include_directories(ws_physics PUBLIC ${PROJECT_SOURCE_DIR})

# Configuration (the TOML schema and the scene schema every stage reads), HDF5, CLI helpers.
add_library(ws_common STATIC config.cpp scene_schema.cpp h5.cpp cli.cpp files.cpp scratch.cpp block_average.cpp checksum.cpp)
target_include_directories(ws_common PUBLIC ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/generated ${HDF5_INCLUDE_DIRS})
target_link_libraries(ws_common PUBLIC fmt::fmt tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json ${HDF5_C_HL_LIBRARIES} ${HDF5_C_LIBRARIES} Eigen3::Eigen)
target_compile_definitions(ws_common PUBLIC ${HDF5_DEFINITIONS})
add_dependencies(ws_common wetshear_version)
