# checks/: falsifiers, monitors, and the `shoal` command-line tool.
add_subdirectory(geometry)
add_subdirectory(worst_case)
add_executable(shoal cli/main.cpp cli/simulate_command.cpp cli/certify_command.cpp cli/geometry_command.cpp cli/worst_case_command.cpp)
target_include_directories(shoal PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(shoal PRIVATE shoal::io shoal::proofs shoal::geometry shoal::checks CLI11::CLI11 shoal_warnings)
install(TARGETS shoal)
