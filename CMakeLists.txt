cmake_minimum_required(VERSION 3.25)
project(shoal VERSION 0.1.0 DESCRIPTION "Leader-follower formation control of marine vehicles, with proofs and checks" LANGUAGES CXX)
# Before any install() rule: CMAKE_INSTALL_INCLUDEDIR and friends are defined here (on a fresh
# configure they would otherwise be empty in core/, and headers would install to /shoal).
include(GNUInstallDirs)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# The build tree's binaries carry the install RUNPATH: the directories of the libraries they link
# outside the loader's defaults (OpenMPI's on Debian), unpadded. CMake's build RPATH held the same
# directory padded with an empty entry ("dir:", room for the install path), and an empty entry is
# the current directory: a library planted in the folder a user ran build/bin/shoal from was
# loaded (tests/hardening/library_path_test.cpp).
set(CMAKE_BUILD_WITH_INSTALL_RPATH ON)
set(CMAKE_INSTALL_RPATH_USE_LINK_PATH ON)

option(SHOAL_BUILD_TESTS "Build the tests" ON)
option(SHOAL_BUILD_BENCH "Build the benchmarks" ON)
set(SHOAL_SANITIZERS "" CACHE STRING "Sanitizers for every target, e.g. address;undefined")
option(SHOAL_BUILD_PYTHON "Build the Python module (python/, pybind11) when pybind11 is found" ON)
# The static libraries also go into the Python module (a shared object), so everything is PIC.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# Every dependency is a Debian package; nothing is downloaded (see the Makefile's deps).
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)

# Warnings in one interface target, applied to the project's own code only.
add_library(shoal_warnings INTERFACE)
target_compile_options(shoal_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                       -Wold-style-cast -Woverloaded-virtual -Wno-deprecated-copy)

# sin, cos, sqrt never set errno in shoal's use, so the compiler may treat them as pure and
# merge repeated calls (R(psi) in the model and in the laws).
add_compile_options(-fno-math-errno)

if(SHOAL_SANITIZERS)
  list(JOIN SHOAL_SANITIZERS "," _shoal_san)
  add_compile_options(-fsanitize=${_shoal_san} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${_shoal_san})
endif()

add_subdirectory(core)
add_subdirectory(proofs)
add_subdirectory(checks)

enable_testing()
if(SHOAL_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(SHOAL_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(SHOAL_BUILD_PYTHON AND NOT SHOAL_SANITIZERS)
  # Debian's Python: its dist-packages hold python3-numpy, which the tests use. Python (with its
  # headers) is looked for first, so that a pybind11 without python3-dev skips the module
  # instead of failing the configure.
  if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python 3.6 COMPONENTS Interpreter Development.Module)
  if(Python_FOUND)
    set(PYBIND11_FINDPYTHON ON)
    find_package(pybind11 CONFIG)
  endif()
  if(Python_FOUND AND pybind11_FOUND)
    add_subdirectory(python)
  else()
    message(STATUS "shoal: Python with its headers (python3-dev) or pybind11 (pybind11-dev) not found: no Python module")
  endif()
endif()
option(SHOAL_BUILD_EXAMPLES "Build the examples (examples/) against the in-tree targets" ON)
if(SHOAL_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

include(CMakePackageConfigHelpers)
include(GNUInstallDirs)
install(EXPORT shoalTargets NAMESPACE shoal:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shoal)
configure_package_config_file(core/shoalConfig.cmake.in ${CMAKE_BINARY_DIR}/shoalConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shoal)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/shoalConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/shoalConfig.cmake ${CMAKE_BINARY_DIR}/shoalConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/shoal)

# The package as a user gets it: install into a temporary prefix, build examples/ against it
# with find_package(shoal), run every example (cmake/test_package.cmake). Not under the
# sanitizers: the installed targets do not carry the sanitizer flags a consumer would need.
if(SHOAL_BUILD_TESTS AND NOT SHOAL_SANITIZERS)
  set(_shoal_package_python)
  if(TARGET shoal_python AND _shoal_python_deps EQUAL 0)
    set(_shoal_package_python -DSHOAL_PYTHON=${Python_EXECUTABLE} -DSHOAL_PYTHON_DIR=${SHOAL_PYTHON_INSTALL_DIR})
  endif()
  add_test(NAME package_consumer
           COMMAND ${CMAKE_COMMAND} -DSHOAL_BUILD=${CMAKE_BINARY_DIR} -DSHOAL_SOURCE=${PROJECT_SOURCE_DIR}
                   -DWORK=${CMAKE_BINARY_DIR}/package-test ${_shoal_package_python}
                   -P ${PROJECT_SOURCE_DIR}/cmake/test_package.cmake)
  set_tests_properties(package_consumer PROPERTIES LABELS "package" TIMEOUT 900)
endif()
