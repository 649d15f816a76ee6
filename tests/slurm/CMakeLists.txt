# SPDX-License-Identifier: GPL-3.0-or-later
# The Slurm launcher's arithmetic (issue 18): requests, chained parts, time formats, job scripts.
# No cluster needed; the real-cluster test is `make test-slurm` (test_slurm.py), kept out of ctest.
add_test(NAME slurm_launcher_requests
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/test_launch.py ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm_launcher_requests PROPERTIES LABELS unit TIMEOUT 60)
