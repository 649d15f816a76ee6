# SPDX-License-Identifier: GPL-3.0-or-later
# The Slurm launcher's arithmetic (issue 18): requests, chained parts, time formats, job scripts.
# No cluster needed; the real-cluster test is `make test-slurm` (test_slurm.py), kept out of ctest
# (about 3 minutes and root); its cluster-free part is slurm_dry_run_and_report_comparison below.
add_test(NAME slurm_launcher_requests
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_launch.py ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm_launcher_requests PROPERTIES LABELS unit TIMEOUT 60)

# The part of `make test-slurm` that needs no cluster (issue 33): the DRY=1 listing of the tiny
# sweep and the report comparison, which ignores only the fields documented as varying.
add_test(NAME slurm_dry_run_and_report_comparison
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_reduced.py ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/bin
                 ${PROJECT_BINARY_DIR}/tests/pipelines/smoke/results/tiny ${CMAKE_CURRENT_BINARY_DIR}/reduced)
set_tests_properties(slurm_dry_run_and_report_comparison PROPERTIES LABELS unit TIMEOUT 120
                     FIXTURES_REQUIRED smoke_results)
set_tests_properties(slurm_launcher_requests slurm_dry_run_and_report_comparison
                     PROPERTIES ENVIRONMENT "${WS_PYTHONPATH}")
