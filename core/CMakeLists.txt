# shoal::core: the library users link. Depends on Eigen only.
add_library(shoal_core
  common/validate.cc
  common/version.cc
  model/medusa_model.cc
  model/cybership2_model.cc
  model/vehicle_model.cc
  model/thrusters.cc
  control/outer_loop.cc
  control/inner_loop.cc
  control/heading_surge.cc
  control/vehicle_loop.cc
  guidance/mission.cc
  guidance/formation_path.cc
  guidance/range_only.cc
  estimation/observer.cc
  estimation/kalman.cc
  sim/scenario.cc
  sim/signals.cc
  sim/simulation.cc
  sim/follower.cc
  sim/sea_trial.cc
  sim/trial_vehicle.cc
  comms/acoustic.cc
  sensors/sensors.cc
)
add_library(shoal::core ALIAS shoal_core)
set_target_properties(shoal_core PROPERTIES EXPORT_NAME core OUTPUT_NAME shoal_core)
target_compile_features(shoal_core PUBLIC cxx_std_20)
target_include_directories(shoal_core PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/shoal>)
target_link_libraries(shoal_core PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:shoal_warnings>)
set_source_files_properties(common/version.cc PROPERTIES COMPILE_DEFINITIONS "SHOAL_VERSION=\"${PROJECT_VERSION}\"")

# shoal::io: scenario files (YAML), CSV/JSON outputs and SVG figures. Kept out of shoal::core
# so that the core stays Eigen-only.
add_library(shoal_io
  io/atomic_file.cc
  io/output_folder.cc
  io/svg_plot.cc
  io/scenario_yaml.cc
  io/outputs.cc
)
add_library(shoal::io ALIAS shoal_io)
set_target_properties(shoal_io PROPERTIES EXPORT_NAME io OUTPUT_NAME shoal_io)
target_link_libraries(shoal_io PUBLIC shoal_core yaml-cpp PRIVATE nlohmann_json::nlohmann_json $<BUILD_INTERFACE:shoal_warnings>)

install(TARGETS shoal_core shoal_io EXPORT shoalTargets)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/shoal/core
        FILES_MATCHING PATTERN "*.h")
