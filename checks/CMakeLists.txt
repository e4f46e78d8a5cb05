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
# shoal::commands: what each long command does, as a call (checks/commands/commands.h); the CLI
# parses options into its requests, and the report calls it.
add_library(shoal_commands commands/simulate.cc commands/certify.cc commands/worst_case.cc
            commands/geometry.cc commands/tune.cc commands/guard.cc)
add_library(shoal::commands ALIAS shoal_commands)
target_compile_features(shoal_commands PUBLIC cxx_std_20)
set_target_properties(shoal_commands PROPERTIES EXPORT_NAME commands OUTPUT_NAME shoal_commands)
target_include_directories(shoal_commands PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(shoal_commands PUBLIC shoal_core shoal_io shoal_proofs shoal_checks shoal_geometry shoal_tune
                      PRIVATE shoal_parallel Threads::Threads $<BUILD_INTERFACE:shoal_warnings>)
# shoal::report: the main job (checks/report/report.h), stage by stage through shoal::commands.
add_library(shoal_report report/report.cc)
add_library(shoal::report ALIAS shoal_report)
target_compile_features(shoal_report PUBLIC cxx_std_20)
set_target_properties(shoal_report PROPERTIES EXPORT_NAME report OUTPUT_NAME shoal_report)
target_include_directories(shoal_report PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(shoal_report PUBLIC shoal_commands
                      PRIVATE shoal_proofs nlohmann_json::nlohmann_json $<BUILD_INTERFACE:shoal_warnings>)
add_executable(shoal cli/main.cpp cli/simulate_command.cpp cli/certify_command.cpp cli/export_coq_command.cpp cli/geometry_command.cpp cli/worst_case_command.cpp cli/tune_command.cpp cli/interrupt.cpp cli/montecarlo_command.cpp cli/soak_command.cpp
               cli/report_command.cpp)
target_include_directories(shoal PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(shoal PRIVATE shoal::io shoal::proofs shoal::checker shoal::geometry shoal::checks shoal::tune shoal::montecarlo shoal::soak shoal::parallel shoal::commands shoal::report nlohmann_json::nlohmann_json CLI11::CLI11 shoal_warnings)
install(TARGETS shoal)

# The libraries of checks/ and their public headers (the CLI's are not).
include(GNUInstallDirs)
install(TARGETS shoal_checks shoal_geometry shoal_tune shoal_montecarlo shoal_soak shoal_parallel shoal_commands shoal_report EXPORT shoalTargets)
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/shoal/checks
        FILES_MATCHING PATTERN "*.h" PATTERN "cli" EXCLUDE PATTERN "command_line.h" EXCLUDE
        PATTERN "progress.h" EXCLUDE)
