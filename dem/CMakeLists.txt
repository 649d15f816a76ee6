# SPDX-License-Identifier: GPL-3.0-or-later
file(GLOB_RECURSE ws_dem_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER ws_dem_sources EXCLUDE REGEX ".*/main\\.cpp$")
list(FILTER ws_dem_sources EXCLUDE REGEX ".*/dem/cg/.*")
list(FILTER ws_dem_sources EXCLUDE REGEX ".*/dem/contact/kernel_.*\\.cpp$")
add_subdirectory(cg)

# The pair law on vector lanes (dem/contact/kernel.hpp), one object per instruction set,
# each compiled for it alone; the portable rest of the build picks one at run time
# (dem/contact/dispatch.*). No -mfma: no fused multiply-add can enter (bitwise equality with
# the scalar path; -ffp-contract=off holds for all code besides).
add_library(ws_dem_kernels OBJECT contact/kernel_sse2.cpp contact/kernel_avx2.cpp contact/kernel_avx512.cpp)
target_link_libraries(ws_dem_kernels PRIVATE ws_common ws_physics OpenMP::OpenMP_CXX)
target_include_directories(ws_dem_kernels PRIVATE ${PROJECT_SOURCE_DIR})
set_source_files_properties(contact/kernel_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2")
set_source_files_properties(contact/kernel_avx512.cpp PROPERTIES COMPILE_OPTIONS "-mavx512f")

add_library(ws_dem STATIC ${ws_dem_sources} $<TARGET_OBJECTS:ws_dem_kernels>)
target_link_libraries(ws_dem PUBLIC ws_cg ws_common ws_physics OpenMP::OpenMP_CXX GSL::gsl)

add_executable(wetshear-dem main.cpp)
target_link_libraries(wetshear-dem PRIVATE ws_dem CLI11::CLI11)
target_compile_definitions(wetshear-dem PRIVATE WS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
