# SPDX-License-Identifier: GPL-3.0-or-later
# Smoke pipeline (issue 10): the tiny sweep end to end; every stage's output exists and parses,
# a second make does nothing, and deleting one run redoes only it and what depends on it.
add_test(NAME pipeline_smoke_tiny
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/smoke.py ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/bin
                 ${CMAKE_CURRENT_BINARY_DIR}/smoke)
set_tests_properties(pipeline_smoke_tiny PROPERTIES LABELS unit TIMEOUT 900)

# The shear-box sweep end to end (issue 31): pipelines/sweeps/box-tiny.toml, its laws from the box
# points, the box's report and runs.csv, make's bookkeeping, the sweep's refusals of the box's keys.
add_test(NAME pipeline_smoke_box_tiny
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/box_smoke.py ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/bin
                 ${CMAKE_CURRENT_BINARY_DIR}/box-smoke)
set_tests_properties(pipeline_smoke_box_tiny PROPERTIES LABELS unit TIMEOUT 900)

# The speed/accuracy study (issue 9) in miniature: pipelines/accuracy/tiny.toml.
add_test(NAME accuracy_smoke_tiny
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/accuracy_smoke.py ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/bin ${CMAKE_CURRENT_BINARY_DIR}/accuracy-smoke)
set_tests_properties(accuracy_smoke_tiny PROPERTIES LABELS unit TIMEOUT 900)

# What a user opens (issue 20): the run file and a cg output read with h5py (typed attributes,
# dimension scales), their XDMF sidecars against the HDF5, binary VTU/VTP against /final.
add_test(NAME user_files_h5py_xdmf_vtk
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/user_files.py ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/bin ${CMAKE_CURRENT_BINARY_DIR}/user-files)
set_tests_properties(user_files_h5py_xdmf_vtk PROPERTIES LABELS unit TIMEOUT 300)

# ParaView itself (Debian paraview, python3-paraview, xvfb): opens the .xmf, the .pvd and the
# revolved view. Skipped (77) where pvpython or xvfb-run is missing; slow: not in make test.
add_test(NAME paraview_opens_outputs
         COMMAND sh -c "command -v pvpython >/dev/null && command -v xvfb-run >/dev/null || exit 77; \
exec xvfb-run -a pvpython \"$0\" \"$1\" \"$2\" \"$3\""
                 ${CMAKE_CURRENT_SOURCE_DIR}/paraview_check.py ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/bin
                 ${CMAKE_CURRENT_BINARY_DIR}/paraview)
set_tests_properties(paraview_opens_outputs PROPERTIES LABELS slow TIMEOUT 600 SKIP_RETURN_CODE 77)

# The report draws the fitted laws (issue 20): report_laws.curve() on synthetic laws, and every
# curve of the smoke sweep's report/curves.json against laws.json; provenance in report.md/PNGs.
set_tests_properties(pipeline_smoke_tiny PROPERTIES FIXTURES_SETUP smoke_results)
add_test(NAME report_curves_match_laws
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report_curves.py ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/smoke/results/tiny)
set_tests_properties(report_curves_match_laws PROPERTIES LABELS unit TIMEOUT 120 FIXTURES_REQUIRED smoke_results)

# The README's stage-by-stage block runs verbatim on the tiny preset (issue 20).
add_test(NAME readme_block_runs
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/readme_block.py ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/bin ${CMAKE_CURRENT_BINARY_DIR}/readme-block)
set_tests_properties(readme_block_runs PROPERTIES LABELS unit TIMEOUT 300)

# Issue 28's tools: the analysis knobs on a tiny run's kept snapshots (pipelines/offsets.py) and the
# table against the study's published values (pipelines/study_compare.py).
add_test(NAME study_tools
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/study_tools.py ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/bin ${CMAKE_CURRENT_BINARY_DIR}/study-tools)
set_tests_properties(study_tools PROPERTIES LABELS unit TIMEOUT 300)
# The report reads at a glance (issue 33): every figure rendered (PNG at 300 dpi and SVG) from
# the smoke sweep's results into a scratch folder, and report.md against laws.json (every
# fitted law with its χ²_red and Birge factor, the resolved table on both bases).
add_test(NAME report_figures_and_tables
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report_figures.py ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/smoke/results/tiny ${CMAKE_CURRENT_BINARY_DIR}/report-figures)
set_tests_properties(report_figures_and_tables PROPERTIES LABELS unit TIMEOUT 300 FIXTURES_REQUIRED smoke_results)

# Data that load in one line (issue 33): runs.csv, pipelines/wetshear_io.py and the worked
# example docs/examples/load_and_plot.py on the smoke sweep's results.
add_test(NAME wetshear_io_loads_results
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/wetshear_io_check.py ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/smoke/results/tiny ${CMAKE_CURRENT_BINARY_DIR}/wetshear-io)
set_tests_properties(wetshear_io_loads_results PROPERTIES LABELS unit TIMEOUT 300 FIXTURES_REQUIRED smoke_results)

# Installed like a program (issue 33): cmake --install to a scratch prefix, then the installed
# wetshear-dem finds its presets beside itself and runs --preset tiny from another directory.
add_test(NAME install_runs_preset
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/install_check.py ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/install)
set_tests_properties(install_runs_preset PROPERTIES LABELS unit TIMEOUT 300)

# Messages and progress (issue 33): the option parsers' errors, calibrate run on a packing, the
# sweep's progress line (pipelines/sweep_progress.py) on the smoke sweep's results.
add_test(NAME messages_and_sweep_progress
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/messages_check.py ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/bin ${CMAKE_CURRENT_BINARY_DIR}/smoke/results/tiny
                 ${CMAKE_CURRENT_BINARY_DIR}/messages)
set_tests_properties(messages_and_sweep_progress PROPERTIES LABELS unit TIMEOUT 120 FIXTURES_REQUIRED smoke_results)

# A sweep file cannot run commands (issue 32 item 1): a corpus of hostile sweep files, each
# refused by pipelines/sweep.py (exit 2) or run under make -n and make with stand-in programs
# without its canary appearing.
add_test(NAME sweep_hostile_files
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/sweep_hostile.py ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/bin ${CMAKE_CURRENT_BINARY_DIR}/sweep-hostile)
set_tests_properties(sweep_hostile_files PROPERTIES LABELS unit TIMEOUT 600)

# Runs and packings shared between sweeps (pipelines/share.py): the tiny sweep again, from the
# smoke test's results, computes nothing and fits the same laws.
add_test(NAME sweep_shares_identical_runs
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/share_runs.py ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/bin
                 ${CMAKE_CURRENT_BINARY_DIR}/smoke/results/tiny ${CMAKE_CURRENT_BINARY_DIR}/share-runs)
set_tests_properties(sweep_shares_identical_runs PROPERTIES LABELS unit TIMEOUT 300 FIXTURES_REQUIRED smoke_results)
# Kept runs (pipelines/sweep.py --keep): the tiny sweep restored from a keep folder alone computes
# nothing and gives the same laws, runs.csv and report; a doctored key or packing is computed again.
add_test(NAME sweep_restores_kept_runs
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/kept_runs.py ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/bin
                 ${CMAKE_CURRENT_BINARY_DIR}/smoke/results/tiny ${CMAKE_CURRENT_BINARY_DIR}/kept-runs)
set_tests_properties(sweep_restores_kept_runs PROPERTIES LABELS unit TIMEOUT 300 FIXTURES_REQUIRED smoke_results)
# The box against the ring (pipelines/box_ring.py, issue 31) on the two smoke sweeps' shared points,
# and its known answers from box documents made of the ring's own figures.
set_tests_properties(pipeline_smoke_box_tiny PROPERTIES FIXTURES_SETUP box_smoke_results)
add_test(NAME box_vs_ring_tiny
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/box_ring_check.py ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/bin
                 ${CMAKE_CURRENT_BINARY_DIR}/smoke/results/tiny ${CMAKE_CURRENT_BINARY_DIR}/box-smoke/results/box-tiny
                 ${CMAKE_CURRENT_BINARY_DIR}/box-vs-ring)
set_tests_properties(box_vs_ring_tiny PROPERTIES LABELS unit TIMEOUT 300 FIXTURES_REQUIRED "smoke_results;box_smoke_results")
# Their imports: the pipelines' modules and checks.py by name (WS_PYTHONPATH, tests/CMakeLists.txt).
set_tests_properties(pipeline_smoke_tiny pipeline_smoke_box_tiny accuracy_smoke_tiny user_files_h5py_xdmf_vtk report_curves_match_laws
                     readme_block_runs study_tools report_figures_and_tables wetshear_io_loads_results
                     install_runs_preset messages_and_sweep_progress sweep_hostile_files sweep_shares_identical_runs sweep_restores_kept_runs box_vs_ring_tiny
                     PROPERTIES ENVIRONMENT "${WS_PYTHONPATH}")

# Issue 29's benchmark tables: pipelines/bench/wedge_summary.py on made-up runs.
add_test(NAME bench_tools
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/bench_tools.py ${PROJECT_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/bench-tools)
set_tests_properties(bench_tools PROPERTIES LABELS unit TIMEOUT 60)
