# checks/: falsifiers, monitors, and the `shoal` command-line tool.
add_executable(shoal cli/main.cpp cli/simulate_command.cpp)
target_include_directories(shoal PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(shoal PRIVATE shoal::io CLI11::CLI11 shoal_warnings)
install(TARGETS shoal)
