# checks/: falsifiers, monitors, and the `shoal` command-line tool.
add_executable(shoal cli/main.cpp cli/simulate_command.cpp cli/certify_command.cpp)
target_include_directories(shoal PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(shoal PRIVATE shoal::io shoal::proofs CLI11::CLI11 shoal_warnings)
install(TARGETS shoal)
