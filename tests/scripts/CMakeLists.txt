# SPDX-License-Identifier: GPL-3.0-or-later
# Repository checks (issue 17): every cited equation and section exists in docs/physics.md and
# nothing points outside the repository; calibrate/ and continuum/ include nothing of dem/ (nor
# of each other); the checkers themselves fail on made-up input.
add_test(NAME citations COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_citations.py --root ${PROJECT_SOURCE_DIR})
add_test(NAME layers COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_layers.py --root ${PROJECT_SOURCE_DIR})
add_test(NAME repository_checks_selftest
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_checks.py ${PROJECT_SOURCE_DIR})
set_tests_properties(citations layers repository_checks_selftest PROPERTIES LABELS unit TIMEOUT 120
                     ENVIRONMENT "${WS_PYTHONPATH}")
