# shoal::soak: the fault-injection soak of issue 9 (checks/soak/soak.h, docs/soak.md).
find_package(Threads REQUIRED)
add_library(shoal_soak soak.cc)
add_library(shoal::soak ALIAS shoal_soak)
set_target_properties(shoal_soak PROPERTIES EXPORT_NAME soak OUTPUT_NAME shoal_soak)
target_compile_features(shoal_soak PUBLIC cxx_std_20)
target_include_directories(shoal_soak PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
target_link_libraries(shoal_soak
  PUBLIC shoal_core
  PRIVATE shoal_io shoal_parallel Threads::Threads nlohmann_json::nlohmann_json $<BUILD_INTERFACE:shoal_warnings>)
