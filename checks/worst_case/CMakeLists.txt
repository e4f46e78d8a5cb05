# shoal::checks: `shoal certify` as a call (checks/certify), trajectory monitors (checks/monitors), the sampled law's linearised period map
# (checks/sampled) and the Ipopt worst-case search with its
# falsify-versus-certify sandwich (checks/worst_case). Ipopt (Debian coinor-libipopt-dev) is
# private to search.cc: no public header includes it.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SHOAL_IPOPT REQUIRED IMPORTED_TARGET ipopt)

add_library(shoal_checks
  search.cc
  vehicle_problem.cc
  follower_problem.cc
  sandwich.cc
  report.cc
  ../monitors/monitors.cc
  ../bounds/input_bounds.cc
  ../sampled/period_map.cc
  ../sampled/period_search.cc
  ../sampled/heading_plan.cc
  ../closed_loop/linearisation.cc
  ../closed_loop/plan.cc
  ../closed_loop/falsify.cc
  ../certify/certify.cc
)
add_library(shoal::checks ALIAS shoal_checks)
set_target_properties(shoal_checks PROPERTIES EXPORT_NAME checks OUTPUT_NAME shoal_checks)
target_compile_features(shoal_checks PUBLIC cxx_std_20)
target_include_directories(shoal_checks PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(shoal_checks
  PUBLIC shoal_core shoal_proofs shoal_parallel
  PRIVATE shoal_io PkgConfig::SHOAL_IPOPT nlohmann_json::nlohmann_json $<BUILD_INTERFACE:shoal_warnings>)
