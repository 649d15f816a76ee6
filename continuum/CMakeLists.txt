file(GLOB_RECURSE ws_continuum_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER ws_continuum_sources EXCLUDE REGEX ".*/main\\.cpp$")
# The scene schema is shared with dem/ (compiled in, not copied).
add_library(ws_continuum STATIC ${ws_continuum_sources} ${PROJECT_SOURCE_DIR}/dem/scene_schema.cpp)
target_link_libraries(ws_continuum PUBLIC ws_common nlohmann_json::nlohmann_json GSL::gsl
  SUNDIALS::cvode_shared SUNDIALS::kinsol_shared SUNDIALS::nvecserial_shared
  SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared)

add_executable(wetshear-continuum main.cpp)
target_link_libraries(wetshear-continuum PRIVATE ws_continuum CLI11::CLI11)
