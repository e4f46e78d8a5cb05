# shoal::parallel: deterministic sharding of indexed work over MPI ranks (checks/parallel/mpi_shard.h)
# and the one thread pool of the searches (checks/parallel/thread_pool.h).
# MPI is optional: SHOAL_MPI is ON when an MPI C++ compiler wrapper is found (Debian libopenmpi-dev);
# without it the library is a plain loop and `shoal` runs as one process.
find_package(MPI COMPONENTS CXX QUIET)
option(SHOAL_MPI "Shard shoal tune over MPI ranks (mpirun -np N shoal tune ...)" ${MPI_CXX_FOUND})
add_library(shoal_parallel mpi_shard.cc thread_pool.cc)
add_library(shoal::parallel ALIAS shoal_parallel)
target_compile_features(shoal_parallel PUBLIC cxx_std_20)
set_target_properties(shoal_parallel PROPERTIES EXPORT_NAME parallel OUTPUT_NAME shoal_parallel)
target_include_directories(shoal_parallel PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/shoal>)
find_package(Threads REQUIRED)
target_link_libraries(shoal_parallel PUBLIC Threads::Threads PRIVATE $<BUILD_INTERFACE:shoal_warnings>)
if(SHOAL_MPI)
  if(NOT MPI_CXX_FOUND)
    message(FATAL_ERROR "SHOAL_MPI is ON but no MPI was found: install libopenmpi-dev (make deps) or pass -DSHOAL_MPI=OFF.")
  endif()
  target_compile_definitions(shoal_parallel PRIVATE SHOAL_HAVE_MPI)
  # OpenMPI is loaded on demand (dlopen, mpi_shard.cc) in a process an MPI launcher started, so
  # that every other run of the tool does not load its eight libraries (about 4 ms of each
  # start-up on the 2-core machine). The library by its full path and soname, found here; another
  # MPI is linked as usual.
  set(_shoal_libmpi "")
  foreach(_lib IN LISTS MPI_CXX_LIBRARIES)
    if(_lib MATCHES "/openmpi/.*/libmpi\\.so$")
      set(_shoal_libmpi "${_lib}")
    endif()
  endforeach()
  if(_shoal_libmpi)
    file(REAL_PATH "${_shoal_libmpi}" _shoal_libmpi_real)
    string(REGEX REPLACE "(libmpi\\.so\\.[0-9]+).*$" "\\1" _shoal_libmpi_soname "${_shoal_libmpi_real}")
    target_include_directories(shoal_parallel SYSTEM PRIVATE ${MPI_CXX_INCLUDE_DIRS})
    target_compile_definitions(shoal_parallel PRIVATE SHOAL_MPI_LIBRARY="${_shoal_libmpi_soname}")
    target_link_libraries(shoal_parallel PRIVATE ${CMAKE_DL_LIBS})
    message(STATUS "shoal: MPI ${MPI_CXX_VERSION} found: SHOAL_MPI=ON, ${_shoal_libmpi_soname} loaded on demand")
  else()
    target_link_libraries(shoal_parallel PRIVATE MPI::MPI_CXX)
    message(STATUS "shoal: MPI ${MPI_CXX_VERSION} found: SHOAL_MPI=ON")
  endif()
else()
  message(STATUS "shoal: SHOAL_MPI=OFF: shoal tune runs as one process")
endif()
