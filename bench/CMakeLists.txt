# Google Benchmark executables, one per area (see bench/README.md). Each is also registered
# with ctest as a smoke run (label "bench"): a minimal time per benchmark, with the speed
# targets asserted at 10x (SHOAL_BENCH_TARGET_FACTOR) to absorb noise on shared CI machines.
find_package(benchmark REQUIRED)

foreach(_name IN ITEMS control model sim formation proofs geometry checks tune filters)
  set(_target ${_name}_benchmark)
  add_executable(${_target} ${_target}.cpp)
  target_include_directories(${_target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_compile_features(${_target} PRIVATE cxx_std_20)
  target_link_libraries(${_target} PRIVATE shoal::core shoal::io shoal::proofs shoal::checker shoal::geometry shoal::checks shoal::tune benchmark::benchmark shoal_warnings)
  # The whole S1 closed-loop certificate (about a minute) is run on demand, not in the smoke run.
  set(_filter "")
  if(_name STREQUAL "proofs")
    set(_filter "--benchmark_filter=-BM_CertifyClosedLoopS1/")
  endif()
  add_test(NAME bench_${_name} COMMAND ${_target} --benchmark_min_time=0.01 ${_filter})
  set_tests_properties(bench_${_name} PROPERTIES
    LABELS bench
    ENVIRONMENT "SHOAL_BENCH_ASSERT=1;SHOAL_BENCH_TARGET_FACTOR=10")
endforeach()
