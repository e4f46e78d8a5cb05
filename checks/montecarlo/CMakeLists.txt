# shoal::montecarlo: seeded Monte Carlo over the Ch. 6 realism (checks/montecarlo/montecarlo.h,
# docs/montecarlo.md); runs shard over MPI ranks through shoal::parallel.
find_package(Threads REQUIRED)
# Boost.Math's Student t (header-only: nothing to link, so not part of the installed interface).
find_package(Boost 1.74 REQUIRED)
add_library(shoal_montecarlo montecarlo.cc)
add_library(shoal::montecarlo ALIAS shoal_montecarlo)
set_target_properties(shoal_montecarlo PROPERTIES EXPORT_NAME montecarlo OUTPUT_NAME shoal_montecarlo)
target_compile_features(shoal_montecarlo PUBLIC cxx_std_20)
target_include_directories(shoal_montecarlo PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(shoal_montecarlo
  PUBLIC shoal_core
  PRIVATE shoal_io shoal_parallel Threads::Threads nlohmann_json::nlohmann_json $<BUILD_INTERFACE:Boost::headers>
          $<BUILD_INTERFACE:shoal_warnings>)
