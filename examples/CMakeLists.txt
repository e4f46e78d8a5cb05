# shoal's examples: programs a user would copy, built against the installed package
# (find_package(shoal)) or, inside shoal's own build, against its targets.
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<shoal's install prefix>
#   cmake --build build-examples && build-examples/embed_loop
# `make test` installs shoal into a temporary prefix and does exactly this (cmake/test_package.cmake).
cmake_minimum_required(VERSION 3.25)
project(shoal_examples LANGUAGES CXX)

if(NOT TARGET shoal::core)
  find_package(shoal 0.1 REQUIRED)
endif()

# A vehicle's main loop: start-up certificate, then state in, torques out at its own rates.
add_executable(embed_loop embed_loop.cpp)
target_link_libraries(embed_loop PRIVATE shoal::core shoal::proofs)
target_compile_features(embed_loop PRIVATE cxx_std_20)

# Certify a gain set, write it, read it back and recheck it; a tampered copy is refused.
add_executable(certify_and_recheck certify_and_recheck.cpp)
target_link_libraries(certify_and_recheck PRIVATE shoal::proofs)
target_compile_features(certify_and_recheck PRIVATE cxx_std_20)

# A scenario from YAML with overrides, simulated, with its per-segment summary.
add_executable(simulate_scenario simulate_scenario.cpp)
target_link_libraries(simulate_scenario PRIVATE shoal::io)
target_compile_features(simulate_scenario PRIVATE cxx_std_20)

# A worst-case search (Ipopt) and a geometry check (CGAL) from C++.
add_executable(worst_case_and_geometry worst_case_and_geometry.cpp)
target_link_libraries(worst_case_and_geometry PRIVATE shoal::checks shoal::geometry)
target_compile_features(worst_case_and_geometry PRIVATE cxx_std_20)
