# Repository checks (issue 17): every cited equation and section exists in docs/physics.md and
# nothing points outside the repository; the checkers themselves fail on made-up input.
add_test(NAME citations COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/scripts/check_citations.py --root ${PROJECT_SOURCE_DIR})
add_test(NAME repository_checks_selftest
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_checks.py ${PROJECT_SOURCE_DIR})
set_tests_properties(citations repository_checks_selftest PROPERTIES LABELS unit TIMEOUT 120)
