# checks/: falsifiers, monitors, and the `shoal` command-line tool.
add_subdirectory(geometry)
add_subdirectory(worst_case)
add_subdirectory(parallel)
add_subdirectory(montecarlo)
add_subdirectory(soak)
# shoal::tune: certified gain selection (checks/tune/tune.h) and `shoal tune` as a call
# (checks/tune/scenario_tune.h).
find_package(Threads REQUIRED)
add_library(shoal_tune tune/tune.cc tune/scenario_tune.cc)
add_library(shoal::tune ALIAS shoal_tune)
target_compile_features(shoal_tune PUBLIC cxx_std_20)
set_target_properties(shoal_tune PROPERTIES EXPORT_NAME tune OUTPUT_NAME shoal_tune)
target_include_directories(shoal_tune PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(shoal_tune PUBLIC shoal_core shoal_proofs shoal_checks Threads::Threads
                      PRIVATE shoal_io shoal_geometry shoal_parallel nlohmann_json::nlohmann_json $<BUILD_INTERFACE:shoal_warnings>)
add_executable(shoal cli/main.cpp cli/simulate_command.cpp cli/certify_command.cpp cli/export_coq_command.cpp cli/geometry_command.cpp cli/worst_case_command.cpp cli/tune_command.cpp cli/montecarlo_command.cpp cli/soak_command.cpp
               cli/report_command.cpp report/report.cc)
target_include_directories(shoal PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(shoal PRIVATE shoal::io shoal::proofs shoal::checker shoal::geometry shoal::checks shoal::tune shoal::montecarlo shoal::soak shoal::parallel nlohmann_json::nlohmann_json CLI11::CLI11 shoal_warnings)
install(TARGETS shoal)

# The libraries of checks/ and their public headers (the CLI's and the report's are not).
include(GNUInstallDirs)
install(TARGETS shoal_checks shoal_geometry shoal_tune shoal_montecarlo shoal_soak shoal_parallel EXPORT shoalTargets)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/shoal/checks
        FILES_MATCHING PATTERN "*.h" PATTERN "cli" EXCLUDE PATTERN "report" EXCLUDE)
