# SPDX-License-Identifier: GPL-3.0-or-later
find_package(GTest QUIET)
if(NOT GTest_FOUND)
  message(FATAL_ERROR "wetshear: GoogleTest not found. Install the Debian package 'libgtest-dev' (or run `make deps`).")
endif()
include(GoogleTest)

# ws_add_tests(<name> <library> <label> <sources...>): one gtest executable whose
# tests are registered with ctest under <label> ("unit" runs in `make test`,
# "slow" is long physics validation, excluded from CI).
function(ws_add_tests name library label)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE ${library} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE WS_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             WS_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

# The Python tests import the pipelines' modules, tests/pipelines/checks.py and the repository
# checkers by their names, as the scripts import each other (ARCHITECTURE.md, pipelines/).
set(WS_PYTHONPATH "PYTHONPATH=${PROJECT_SOURCE_DIR}/pipelines:${PROJECT_SOURCE_DIR}/tests/pipelines:${PROJECT_SOURCE_DIR}/scripts")

foreach(stage physics common dem cg calibrate continuum pipelines scripts fuzz slurm)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${stage}/CMakeLists.txt)
    add_subdirectory(${stage})
  endif()
endforeach()
