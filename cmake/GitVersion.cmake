# SPDX-License-Identifier: GPL-3.0-or-later
# Writes the version header (common/version.hpp.in) with the git state of the source tree
# at build time. Run by the custom target `wetshear_version` on every build (top-level
# CMakeLists.txt); configure_file rewrites the header only when its content changes, so an
# unchanged tree recompiles nothing, while a commit or an edit (dirty flag) is picked up
# without re-running CMake.
# Inputs: SOURCE_DIR, BINARY_DIR, PROJECT_VERSION.
execute_process(COMMAND git describe --always --dirty --tags
  WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE WETSHEAR_GIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
execute_process(COMMAND git rev-parse HEAD
  WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE WETSHEAR_GIT_HASH OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
execute_process(COMMAND git status --porcelain --untracked-files=no
  WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE git_status RESULT_VARIABLE git_rc ERROR_QUIET)
if(NOT WETSHEAR_GIT)
  set(WETSHEAR_GIT "unknown")
endif()
if(NOT WETSHEAR_GIT_HASH)
  set(WETSHEAR_GIT_HASH "unknown")
endif()
if(git_rc EQUAL 0 AND git_status STREQUAL "")
  set(WETSHEAR_GIT_DIRTY false)
else()
  set(WETSHEAR_GIT_DIRTY true)  # edited, or not a git checkout: the hash does not tell the source
endif()
configure_file(${SOURCE_DIR}/common/version.hpp.in ${BINARY_DIR}/generated/wetshear_version.hpp @ONLY)
