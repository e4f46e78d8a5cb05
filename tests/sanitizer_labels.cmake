# Run by ctest (a TEST_INCLUDE_FILES script, after the tests catch_discover_tests found): gives
# the label `sanitizer-heavy` to the test cases that the Catch2 test spec SHOAL_SANITIZER_HEAVY
# selects (tests/CMakeLists.txt), so the sanitizer stage of `make test` can leave them out
# (the `asan` test preset excludes the label; docs/reliability.md says which and why).
# Set by the generated wrapper: _shoal_tests_exe, _shoal_heavy_spec.
if(NOT DEFINED shoal_tests_TESTS OR NOT EXISTS "${_shoal_tests_exe}")
  return()
endif()
# Catch2 v2 returns the number of listed tests as the exit code of --list-*: not an error.
execute_process(COMMAND "${_shoal_tests_exe}" --list-test-names-only "${_shoal_heavy_spec}"
                OUTPUT_VARIABLE _shoal_heavy RESULT_VARIABLE _shoal_rc)
string(REPLACE "\n" ";" _shoal_heavy "${_shoal_heavy}")
foreach(_shoal_name IN LISTS _shoal_heavy)
  if(_shoal_name STREQUAL "")
    continue()
  endif()
  list(FIND shoal_tests_TESTS "${_shoal_name}" _shoal_index)
  if(_shoal_index GREATER -1)
    set_tests_properties("${_shoal_name}" PROPERTIES LABELS "unit;sanitizer-heavy")
  endif()
endforeach()
