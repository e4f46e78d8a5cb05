find_package(Catch2 2 REQUIRED)
find_package(rapidcheck REQUIRED)
include(Catch)

# One executable for every test file under tests/ (tests/<folder>/<unit>_test.cpp mirrors
# the source tree).
file(GLOB_RECURSE SHOAL_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(shoal_tests main.cpp common/allocation_counter.cc ${SHOAL_TEST_SOURCES})
target_include_directories(shoal_tests PRIVATE ${PROJECT_SOURCE_DIR})
# MPFR (with GMP) is the independent high-precision reference of tests/proofs/interval_test.cpp.
find_path(SHOAL_MPFR_INCLUDE_DIR mpfr.h)
find_library(SHOAL_MPFR_LIBRARY NAMES mpfr)
find_library(SHOAL_GMP_LIBRARY NAMES gmp)
if(NOT SHOAL_MPFR_INCLUDE_DIR OR NOT SHOAL_MPFR_LIBRARY OR NOT SHOAL_GMP_LIBRARY)
  message(FATAL_ERROR "MPFR not found: install the Debian package libmpfr-dev (make deps).")
endif()
target_include_directories(shoal_tests PRIVATE ${SHOAL_MPFR_INCLUDE_DIR})
target_link_libraries(shoal_tests PRIVATE shoal::core shoal::io shoal::proofs shoal::checker shoal::geometry shoal::checks shoal::tune shoal::montecarlo shoal::soak shoal::parallel shoal::commands shoal::report Catch2::Catch2 rapidcheck shoal_warnings
                      ${SHOAL_MPFR_LIBRARY} ${SHOAL_GMP_LIBRARY})
target_compile_definitions(shoal_tests PRIVATE SHOAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                           SHOAL_CLI="$<TARGET_FILE:shoal>")
if(SHOAL_MPI_ON_DEMAND)
  target_compile_definitions(shoal_tests PRIVATE SHOAL_MPI_ON_DEMAND)
endif()
add_dependencies(shoal_tests shoal)
# -w NoTests: an entry that matches no test case fails, so a name ctest cannot carry
# (one with ';' or '[') shows up instead of silently passing.
catch_discover_tests(shoal_tests EXTRA_ARGS -w NoTests PROPERTIES LABELS unit)

# The test cases the sanitizer stage of `make test` leaves out (label sanitizer-heavy, set at
# ctest time by sanitizer_labels.cmake; the `asan` test preset excludes it): a Catch2 test spec,
# tags or names joined by ','. docs/reliability.md lists them and says why.
set(SHOAL_SANITIZER_HEAVY
    "Prop42: negative controls*,Prop46: a station-keeping level set*,Prop46: negative controls*,\
CertifyCli: --prop 4.6*,CertificateFaults: an input moved far*,CertificateFaults: shoal recheck exits*,\
Tune: a small box*,Tune: a box that straddles*,Tune: the result does not depend*,TuneCli: tune writes*,\
SearchWithIpopt: on S1*,Sampled: a band of S1's straight passes at 500 Hz*,ClosedLoop: a current is an input*,\
ClosedLoop: with thrusters the forces*,Prop46Checker: a passed*,TuneCli: --rate refuses*,\
Worst case: the closed-loop sandwich certifies*")
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/sanitizer_labels.cmake CONTENT
"set(_shoal_tests_exe [==[$<TARGET_FILE:shoal_tests>]==])
set(_shoal_heavy_spec [==[${SHOAL_SANITIZER_HEAVY}]==])
include([==[${CMAKE_CURRENT_SOURCE_DIR}/sanitizer_labels.cmake]==])
")
set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES
             ${CMAKE_CURRENT_BINARY_DIR}/sanitizer_labels.cmake)

# libFuzzer harnesses: only in the clang `fuzz` preset (make fuzz), docs/reliability.md.
option(SHOAL_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang only)" OFF)
if(SHOAL_FUZZ)
  add_subdirectory(fuzz)
else()
  # Without libFuzzer the same harnesses replay their seed corpora once (tests/fuzz/replay_main.cpp):
  # ctest fuzz_seeds.<harness>, in the release and the sanitizer stage of make test.
  set(_shoal_harnesses scenario certificate measurements set recheck)
  # The measurement harness reads its bytes with LLVM's header-only FuzzedDataProvider (clang's
  # resource folder, Debian package libclang-rt-14-dev, which make deps installs).
  file(GLOB _shoal_clang_includes /usr/lib/llvm-*/lib/clang/*/include)
  find_path(SHOAL_FUZZED_DATA_PROVIDER_DIR fuzzer/FuzzedDataProvider.h HINTS ${_shoal_clang_includes})
  if(NOT SHOAL_FUZZED_DATA_PROVIDER_DIR)
    message(STATUS "fuzzer/FuzzedDataProvider.h not found: fuzz_seeds.measurements is not built")
    list(REMOVE_ITEM _shoal_harnesses measurements)
  endif()
  set(_shoal_harness_sources "")
  foreach(h IN LISTS _shoal_harnesses)
    list(APPEND _shoal_harness_sources fuzz/${h}_fuzz.cpp)
    set_source_files_properties(fuzz/${h}_fuzz.cpp PROPERTIES COMPILE_DEFINITIONS "LLVMFuzzerTestOneInput=ShoalFuzz_${h}")
  endforeach()
  add_executable(fuzz_replay fuzz/replay_main.cpp ${_shoal_harness_sources})
  target_include_directories(fuzz_replay PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_replay PRIVATE shoal::core shoal::io shoal::proofs shoal_warnings)
  target_compile_definitions(fuzz_replay PRIVATE SHOAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(SHOAL_FUZZED_DATA_PROVIDER_DIR)
    # Only that one header is needed from there; -idirafter keeps clang's other headers (its
    # stddef.h and intrinsics) behind g++'s own.
    set_property(SOURCE fuzz/measurements_fuzz.cpp APPEND PROPERTY COMPILE_OPTIONS
                 "-idirafter${SHOAL_FUZZED_DATA_PROVIDER_DIR}")
  else()
    target_compile_definitions(fuzz_replay PRIVATE SHOAL_NO_MEASUREMENTS_HARNESS)
  endif()
  set(_seeds_scenario ${PROJECT_SOURCE_DIR}/tests/data/scenarios ${PROJECT_SOURCE_DIR}/docs/scenarios)
  set(_seeds_certificate ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/seeds/certificate)
  set(_seeds_measurements ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/seeds/measurements)
  set(_seeds_set ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/seeds/set)
  set(_seeds_recheck ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/seeds/recheck)
  foreach(h IN LISTS _shoal_harnesses)
    add_test(NAME fuzz_seeds.${h} COMMAND fuzz_replay ${h} ${_seeds_${h}})
    set_tests_properties(fuzz_seeds.${h} PROPERTIES LABELS fuzz-seeds)
  endforeach()
endif()
