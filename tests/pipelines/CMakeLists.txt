# Smoke pipeline (issue 10): the tiny sweep end to end; every stage's output exists and parses,
# a second make does nothing, and deleting one run redoes only it and what depends on it.
add_test(NAME pipeline_smoke_tiny
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/smoke.py ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR}/bin
                 ${CMAKE_CURRENT_BINARY_DIR}/smoke)
set_tests_properties(pipeline_smoke_tiny PROPERTIES LABELS unit TIMEOUT 900)

# The speed/accuracy study (issue 9) in miniature: pipelines/accuracy/tiny.toml.
add_test(NAME accuracy_smoke_tiny
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/accuracy_smoke.py ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/bin ${CMAKE_CURRENT_BINARY_DIR}/accuracy-smoke)
set_tests_properties(accuracy_smoke_tiny PROPERTIES LABELS unit TIMEOUT 900)
