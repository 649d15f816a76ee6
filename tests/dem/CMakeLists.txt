# SPDX-License-Identifier: GPL-3.0-or-later
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
ws_add_tests(test_dem ws_dem unit ${sources})
add_test(NAME kernel_objects
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_kernel_objects.py $<TARGET_OBJECTS:ws_dem_kernels>
         COMMAND_EXPAND_LISTS)
set_tests_properties(kernel_objects PROPERTIES LABELS unit)
