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
# Under AddressSanitizer (make test-sanitize) these tests feed damaged HDF5 files: libhdf5 keeps one
# allocation of a file it failed to open when the program refuses it (exit 2), which LeakSanitizer
# would report and turn into exit 1. The suppression covers libhdf5's allocations in these three
# tests only; every other test keeps leak detection whole. WETSHEAR_SANITIZED=1 tells the scripts to
# skip what an instrumented binary cannot do (ulimit -v; reaching the guard of libhdf5's own fault).
if(WETSHEAR_SANITIZE)
  foreach(t reliability_regressions reliability_hangs fuzz_sample)
    set_property(TEST ${t} APPEND PROPERTY ENVIRONMENT WETSHEAR_SANITIZED=1
                 "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan-libhdf5.supp:print_suppressions=0")
  endforeach()
endif()
