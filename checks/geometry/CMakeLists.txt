# shoal::geometry: CGAL geometry checks (separation, formation design, certified separation,
# range-only geometry, acoustic reach). CGAL (Debian libcgal-dev, header-only) is private to
# this folder: only exact.cc and neighbours.cc include it, and no public header does. CGAL's
# target adds -frounding-math (needed by its interval filters) to these sources.
find_package(CGAL 5 REQUIRED)

add_library(shoal_geometry
  exact.cc
  neighbours.cc
  separation.cc
  formation_design.cc
  range_geometry.cc
  analysis.cc
  report.cc
)
add_library(shoal::geometry ALIAS shoal_geometry)
set_target_properties(shoal_geometry PROPERTIES EXPORT_NAME geometry OUTPUT_NAME shoal_geometry)
target_compile_features(shoal_geometry PUBLIC cxx_std_20)
target_link_libraries(shoal_geometry
  PUBLIC shoal_core shoal_proofs shoal_checks
  PRIVATE shoal_io CGAL::CGAL nlohmann_json::nlohmann_json $<BUILD_INTERFACE:shoal_warnings>)
