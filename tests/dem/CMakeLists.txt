# SPDX-License-Identifier: GPL-3.0-or-later
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
ws_add_tests(test_dem ws_dem unit ${sources})
add_test(NAME kernel_objects
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_kernel_objects.py $<TARGET_OBJECTS:ws_dem_kernels>
         COMMAND_EXPAND_LISTS)
set_tests_properties(kernel_objects PROPERTIES LABELS unit)

# The law of test_new_law.cpp on lanes (ARCHITECTURE.md, "How to add a contact law", step 2): one
# object per instruction set, compiled as the library's kernels are (dem/CMakeLists.txt).
target_sources(test_dem PRIVATE new_law_kernel_sse2.cpp new_law_kernel_avx2.cpp new_law_kernel_avx512.cpp)
set_source_files_properties(new_law_kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
set_source_files_properties(new_law_kernel_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f")
