# The Python package: `import shoal` (pybind11, Debian pybind11-dev and python3-dev; the tests
# use python3-numpy). Built for the system's Python (/usr/bin/python3, whose dist-packages hold
# Debian's numpy), into build/python/shoal*.so; PYTHONPATH=build/python python3 -c "import shoal".
set(SHOAL_PYTHON_MODULE_DIR ${CMAKE_BINARY_DIR}/python)
pybind11_add_module(shoal_python shoal_module.cpp)
set_target_properties(shoal_python PROPERTIES OUTPUT_NAME shoal LIBRARY_OUTPUT_DIRECTORY ${SHOAL_PYTHON_MODULE_DIR})
target_include_directories(shoal_python PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(shoal_python PRIVATE shoal::core shoal::io shoal::proofs shoal::checks shoal::geometry shoal_warnings)

# The test needs numpy in the interpreter the module is built for (python3-numpy).
if(SHOAL_BUILD_TESTS)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import numpy" RESULT_VARIABLE _shoal_numpy OUTPUT_QUIET ERROR_QUIET)
  if(_shoal_numpy EQUAL 0)
    add_test(NAME python_bindings COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tests/python/test_shoal.py)
    set_tests_properties(python_bindings PROPERTIES LABELS "python" ENVIRONMENT "PYTHONPATH=${SHOAL_PYTHON_MODULE_DIR}")
  else()
    message(STATUS "shoal: ${Python_EXECUTABLE} has no numpy (python3-numpy): the Python test is not registered")
  endif()
endif()
