# The package test (ctest package_consumer): shoal installed into a temporary prefix, examples/
# configured against it with find_package(shoal) alone, built, and every example run. A broken
# package (a missing target, header or dependency in shoalConfig.cmake) fails here.
# With the Python package (SHOAL_PYTHON, the interpreter, and SHOAL_PYTHON_DIR, its install
# folder under the prefix), the installed `import shoal` runs the notebook example.
# Arguments: SHOAL_BUILD (the build tree), SHOAL_SOURCE, WORK (a scratch folder).
file(REMOVE_RECURSE ${WORK})
set(prefix ${WORK}/prefix)
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed (${rc}): ${ARGN}\n${out}\n${err}")
  endif()
  message("${out}")
endfunction()
run(${CMAKE_COMMAND} --install ${SHOAL_BUILD} --prefix ${prefix})
# Only the public headers: the internal ones must not be installed.
if(EXISTS ${prefix}/include/shoal/proofs/obligation_helpers.h)
  message(FATAL_ERROR "the internal header proofs/obligation_helpers.h is installed")
endif()
run(${CMAKE_COMMAND} -S ${SHOAL_SOURCE}/examples -B ${WORK}/consumer -DCMAKE_BUILD_TYPE=Release
    -DCMAKE_PREFIX_PATH=${prefix})
run(${CMAKE_COMMAND} --build ${WORK}/consumer -j 2)
foreach(example embed_loop certify_and_recheck simulate_scenario worst_case_and_geometry)
  run(${WORK}/consumer/${example})
endforeach()
if(SHOAL_PYTHON)
  if(NOT EXISTS ${prefix}/${SHOAL_PYTHON_DIR}/shoal/__init__.py)
    message(FATAL_ERROR "the Python package is not installed in ${prefix}/${SHOAL_PYTHON_DIR}")
  endif()
  run(${CMAKE_COMMAND} -E env PYTHONPATH=${prefix}/${SHOAL_PYTHON_DIR} MPLBACKEND=Agg
      ${SHOAL_PYTHON} -c "import shoal, sys; assert shoal.__file__.startswith(sys.argv[1]), shoal.__file__"
      ${prefix})
  run(${CMAKE_COMMAND} -E env PYTHONPATH=${prefix}/${SHOAL_PYTHON_DIR} MPLBACKEND=Agg
      ${SHOAL_PYTHON} ${SHOAL_SOURCE}/examples/python/notebook.py ${WORK})
endif()
