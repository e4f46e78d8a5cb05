# The Python package: `import shoal` (pybind11, Debian pybind11-dev and python3-dev; the tests
# use python3-numpy, python3-pytest and python3-matplotlib). Built for the system's Python
# (/usr/bin/python3, whose dist-packages hold Debian's numpy) into build/python/shoal/: the
# compiled _shoal module beside the package's Python files. From the build tree:
#   PYTHONPATH=build/python python3 -c "import shoal; print(shoal.simulate('S3')['scenario'])"
# Installed by `cmake --install` into <prefix>/${SHOAL_PYTHON_INSTALL_DIR}.
set(SHOAL_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/shoal)
pybind11_add_module(shoal_python shoal_module.cpp)
set_target_properties(shoal_python PROPERTIES OUTPUT_NAME _shoal LIBRARY_OUTPUT_DIRECTORY ${SHOAL_PYTHON_PACKAGE_DIR})
target_include_directories(shoal_python PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(shoal_python PRIVATE shoal::core shoal::io shoal::proofs shoal::checks shoal::geometry shoal::tune shoal::parallel
                      shoal::montecarlo shoal_warnings)
set(SHOAL_PYTHON_SOURCES shoal/__init__.py shoal/plot.py)
foreach(file ${SHOAL_PYTHON_SOURCES})
  configure_file(${file} ${CMAKE_BINARY_DIR}/python/${file} COPYONLY)
endforeach()

# Where `cmake --install` puts the package: the site directory Debian's python3 reads under
# /usr/local (lib/python3.N/dist-packages); with another prefix, put <prefix>/<this> on PYTHONPATH.
set(SHOAL_PYTHON_INSTALL_DIR "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages"
    CACHE STRING "Install directory of the Python package, relative to the prefix")
install(TARGETS shoal_python LIBRARY DESTINATION ${SHOAL_PYTHON_INSTALL_DIR}/shoal)
install(FILES ${SHOAL_PYTHON_SOURCES} DESTINATION ${SHOAL_PYTHON_INSTALL_DIR}/shoal)

# The tests need numpy, pytest and matplotlib in the interpreter the module is built for.
if(SHOAL_BUILD_TESTS)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import numpy, pytest, matplotlib" RESULT_VARIABLE _shoal_python_deps
                  OUTPUT_QUIET ERROR_QUIET)
  set(_shoal_python_deps ${_shoal_python_deps} PARENT_SCOPE)  # the package test runs the installed module
  if(_shoal_python_deps EQUAL 0)
    add_test(NAME python_bindings
             COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
    set_tests_properties(python_bindings PROPERTIES LABELS "python" ENVIRONMENT
                         "PYTHONPATH=${CMAKE_BINARY_DIR}/python;SHOAL_CLI=$<TARGET_FILE:shoal>;MPLBACKEND=Agg")
  else()
    message(STATUS "shoal: ${Python_EXECUTABLE} lacks numpy, pytest or matplotlib (python3-numpy, python3-pytest, "
                   "python3-matplotlib): the Python tests are not registered")
  endif()
endif()
