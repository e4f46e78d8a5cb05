// Test main. rapidcheck is seeded (RC_PARAMS) unless the caller chose a seed, so every run is
// repeatable; set RC_PARAMS="seed=N" (or "max_success=10000") to explore further.
#define CATCH_CONFIG_RUNNER
#include <cstdlib>

#include <catch2/catch.hpp>

int main(int argc, char* argv[]) {
  setenv("RC_PARAMS", "seed=20140101", /*overwrite=*/0);
  return Catch::Session().run(argc, argv);
}
