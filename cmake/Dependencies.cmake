# SPDX-License-Identifier: GPL-3.0-or-later
# Every external dependency is a Debian package listed in packages.txt.
# A missing one stops configuration with the name of the package to install.
macro(wetshear_require what package)
  if(NOT ${what})
    message(FATAL_ERROR "wetshear: ${ARGN} not found. Install the Debian package '${package}' "
                        "(or run `make deps`, which installs everything in packages.txt).")
  endif()
endmacro()

find_package(Eigen3 3.3 QUIET NO_MODULE)
wetshear_require(Eigen3_FOUND libeigen3-dev "Eigen3")

find_package(HDF5 QUIET COMPONENTS C HL)  # HL: dimension scales (H5DS)
wetshear_require(HDF5_FOUND libhdf5-dev "HDF5 (C library)")

find_package(GSL QUIET)
wetshear_require(GSL_FOUND libgsl-dev "GSL")

find_package(Ceres QUIET)
wetshear_require(Ceres_FOUND libceres-dev "Ceres Solver")

find_package(SUNDIALS QUIET)
wetshear_require(SUNDIALS_FOUND libsundials-dev "SUNDIALS")

find_package(tomlplusplus QUIET)
wetshear_require(tomlplusplus_FOUND libtomlplusplus-dev "toml++")

find_package(CLI11 QUIET)
if(NOT CLI11_FOUND)
  find_path(CLI11_INCLUDE_DIR CLI/CLI.hpp)
  wetshear_require(CLI11_INCLUDE_DIR libcli11-dev "CLI11")
  add_library(CLI11::CLI11 INTERFACE IMPORTED)
  target_include_directories(CLI11::CLI11 INTERFACE ${CLI11_INCLUDE_DIR})
endif()

find_package(fmt QUIET)
wetshear_require(fmt_FOUND libfmt-dev "fmt")

find_package(nlohmann_json 3 QUIET)
wetshear_require(nlohmann_json_FOUND nlohmann-json3-dev "nlohmann-json")

find_package(OpenMP QUIET COMPONENTS CXX)
wetshear_require(OpenMP_CXX_FOUND build-essential "OpenMP (g++ -fopenmp)")

find_package(Threads REQUIRED)
