# SPDX-License-Identifier: GPL-3.0-or-later
# Reliability (issue 22, docs/reliability.md): the regression of each reported fault, and a
# fixed-seed sample of the fuzz suite (the full >= 5000 cases: `make test-fuzz`).
add_test(NAME reliability_regressions
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/regressions.py ${PROJECT_BINARY_DIR}/bin
                 ${CMAKE_CURRENT_BINARY_DIR}/regressions)
set_tests_properties(reliability_regressions PROPERTIES LABELS unit TIMEOUT 600)
# The hang of a damaged global heap and signals before compute: each invocation has its own
# timeout, and the TIMEOUT makes a hang of the script itself a failure rather than a wait.
add_test(NAME reliability_hangs
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/hang_regressions.py ${PROJECT_BINARY_DIR}/bin
                 ${CMAKE_CURRENT_BINARY_DIR}/hangs)
set_tests_properties(reliability_hangs PROPERTIES LABELS unit TIMEOUT 400)
add_test(NAME fuzz_sample
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/fuzz.py --bin ${PROJECT_BINARY_DIR}/bin
                 --work ${CMAKE_CURRENT_BINARY_DIR}/sample --cases 200 --seed 7 --jobs 1)
set_tests_properties(fuzz_sample PROPERTIES LABELS unit TIMEOUT 600)
