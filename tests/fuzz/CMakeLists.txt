# libFuzzer harnesses (docs/reliability.md). Built only with clang, in the `fuzz` preset
# (`make fuzz`), where every library is compiled with -fsanitize=fuzzer-no-link,address,undefined.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SHOAL_FUZZ needs clang (libFuzzer): configure with the `fuzz` preset")
endif()

function(shoal_add_fuzzer name source)
  add_executable(${name} ${source})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARGN} shoal_warnings)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

shoal_add_fuzzer(fuzz_scenario scenario_fuzz.cpp shoal::io)
shoal_add_fuzzer(fuzz_certificate certificate_fuzz.cpp shoal::proofs)
shoal_add_fuzzer(fuzz_measurements measurements_fuzz.cpp shoal::core)
shoal_add_fuzzer(fuzz_set set_fuzz.cpp shoal::io)
shoal_add_fuzzer(fuzz_recheck recheck_fuzz.cpp shoal::proofs)
