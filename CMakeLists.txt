# SPDX-License-Identifier: GPL-3.0-or-later
cmake_minimum_required(VERSION 3.22)
project(wetshear VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(WETSHEAR_WERROR "Treat warnings as errors" OFF)
option(WETSHEAR_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(WETSHEAR_NATIVE "Optimise for the build machine (-march=native)" OFF)
option(WETSHEAR_TESTS "Build the tests" ON)

include(cmake/Dependencies.cmake)

add_compile_options(-Wall -Wextra -Wpedantic)
# sqrt and friends inline without the errno branch (the code never reads errno), and no
# floating-point traps assumed (the code never enables them), so that loop-invariant
# divisions inside branches of the pair loop are computed once. Neither changes a result.
add_compile_options(-fno-math-errno -fno-trapping-math)
# No contraction of a * b + c into fused multiply-adds (GCC contracts by default where the
# target has FMA, e.g. -march=native): the compiler would contract each inlined copy of a
# formula its own way, and the deterministic mode's bitwise equality across thread counts,
# the scalar and vector pair loops (dem/contact/dispatch.hpp) and the kept/unkept pair
# results would then hold on baseline x86-64 (no FMA) only; ctest kernel_objects checks the
# lane kernels for FMA instructions. Without FMA in the target this changes nothing.
add_compile_options(-ffp-contract=off)
if(WETSHEAR_WERROR)
  add_compile_options(-Werror)
endif()
if(WETSHEAR_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()
if(WETSHEAR_NATIVE)
  add_compile_options(-march=native)
endif()

# Version header: project version plus the git state, refreshed on every build (not only
# at configure time) by a custom target; the header changes only when the state does.
set(WETSHEAR_VERSION_HEADER ${CMAKE_BINARY_DIR}/generated/wetshear_version.hpp)
set(wetshear_version_cmd ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DBINARY_DIR=${CMAKE_BINARY_DIR}
    -DPROJECT_VERSION=${PROJECT_VERSION} -P ${CMAKE_SOURCE_DIR}/cmake/GitVersion.cmake)
execute_process(COMMAND ${wetshear_version_cmd})  # so that the header exists at configure time too
add_custom_target(wetshear_version ALL COMMAND ${wetshear_version_cmd} BYPRODUCTS ${WETSHEAR_VERSION_HEADER}
                  COMMENT "git state for the version header" VERBATIM)

add_subdirectory(common)
add_subdirectory(dem)
add_subdirectory(calibrate)
add_subdirectory(continuum)

# Each stage depends on common/ (ws_common, the physics core ws_physics) and on nothing of the
# other stages (ARCHITECTURE.md). The includes are checked by scripts/check_layers.py (ctest
# "layers"); the links here, at configure time.
foreach(stage ws_calibrate ws_continuum)
  get_target_property(stage_links ${stage} LINK_LIBRARIES)
  foreach(forbidden ws_dem ws_cg ws_calibrate ws_continuum)
    if(NOT forbidden STREQUAL stage AND forbidden IN_LIST stage_links)
      message(FATAL_ERROR "wetshear: ${stage} links ${forbidden}; a stage may depend on common/ only")
    endif()
  endforeach()
endforeach()

if(WETSHEAR_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# `cmake --install build --prefix PREFIX` (`make install PREFIX=...`): the three programs in
# PREFIX/bin and the scene presets in PREFIX/share/wetshear/scenes, where an installed
# wetshear-dem looks for `--preset NAME` (dem/presets.cpp: relative to its own path).
install(TARGETS wetshear-dem wetshear-calibrate wetshear-continuum RUNTIME DESTINATION bin)
install(DIRECTORY pipelines/scenes/ DESTINATION share/wetshear/scenes FILES_MATCHING PATTERN "*.toml")
# The Python loader (docs/loading-data.md) and the one module it imports, where Debian's python3
# finds modules of a prefix: PREFIX/lib/python3.X/dist-packages (/usr/local: on sys.path as it is).
execute_process(COMMAND /usr/bin/python3 -c "import sys; print(f'python3.{sys.version_info.minor}')"
                OUTPUT_VARIABLE ws_python_version OUTPUT_STRIP_TRAILING_WHITESPACE RESULT_VARIABLE ws_python_rc)
if(NOT ws_python_rc EQUAL 0)
  set(ws_python_version python3)
endif()
set(WETSHEAR_PYTHON_DIR "lib/${ws_python_version}/dist-packages" CACHE STRING
    "where cmake --install puts the Python loader wetshear_io, relative to the prefix")
install(FILES pipelines/wetshear_io.py pipelines/report_laws.py DESTINATION ${WETSHEAR_PYTHON_DIR})
