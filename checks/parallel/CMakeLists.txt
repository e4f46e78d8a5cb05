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
set(SHOAL_MPI_ON_DEMAND OFF CACHE INTERNAL "OpenMPI is opened on demand, not linked")
if(SHOAL_MPI)
  if(NOT MPI_CXX_FOUND)
    message(FATAL_ERROR "SHOAL_MPI is ON but no MPI was found: install libopenmpi-dev (make deps) or pass -DSHOAL_MPI=OFF.")
  endif()
  target_compile_definitions(shoal_parallel PRIVATE SHOAL_HAVE_MPI)
  # OpenMPI is loaded on demand (dlopen, mpi_shard.cc) in a process an MPI launcher started, so
  # that every other run of the tool does not load its eight libraries (about 3 ms of each
  # start-up on the 2-core machine). OpenMPI is recognised by its header (OPEN_MPI), its C
  # library by FindMPI; the soname and the full path are compiled in. Another MPI is linked as
  # usual.
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_INCLUDES ${MPI_CXX_INCLUDE_DIRS})
  set(CMAKE_REQUIRED_QUIET ON)
  check_cxx_source_compiles("#define OMPI_SKIP_MPICXX 1
#include <mpi.h>
#ifndef OPEN_MPI
#error not OpenMPI
#endif
int main() { return 0; }" SHOAL_MPI_IS_OPENMPI)
  unset(CMAKE_REQUIRED_INCLUDES)
  unset(CMAKE_REQUIRED_QUIET)
  set(_shoal_libmpi "")
  if(SHOAL_MPI_IS_OPENMPI)
    if(MPI_mpi_LIBRARY)
      set(_shoal_libmpi "${MPI_mpi_LIBRARY}")
    else()
      foreach(_lib IN LISTS MPI_CXX_LIBRARIES)
        if(_lib MATCHES "/libmpi\\.so$")
          set(_shoal_libmpi "${_lib}")
        endif()
      endforeach()
    endif()
  endif()
  if(_shoal_libmpi)
    file(REAL_PATH "${_shoal_libmpi}" _shoal_libmpi_real)
    string(REGEX REPLACE "(libmpi\\.so\\.[0-9]+).*$" "\\1" _shoal_libmpi_path "${_shoal_libmpi_real}")
    get_filename_component(_shoal_libmpi_soname "${_shoal_libmpi_path}" NAME)
    target_include_directories(shoal_parallel SYSTEM PRIVATE ${MPI_CXX_INCLUDE_DIRS})
    target_compile_definitions(shoal_parallel PRIVATE SHOAL_MPI_LIBRARY="${_shoal_libmpi_path}"
                               SHOAL_MPI_SONAME="${_shoal_libmpi_soname}")
    target_link_libraries(shoal_parallel PRIVATE ${CMAKE_DL_LIBS})
    set(SHOAL_MPI_ON_DEMAND ON CACHE INTERNAL "OpenMPI is opened on demand, not linked")
    message(STATUS "shoal: MPI ${MPI_CXX_VERSION} found: SHOAL_MPI=ON, OpenMPI ${_shoal_libmpi_soname} (${_shoal_libmpi_path}) opened on demand")
  else()
    target_link_libraries(shoal_parallel PRIVATE MPI::MPI_CXX)
    message(STATUS "shoal: MPI ${MPI_CXX_VERSION} found: SHOAL_MPI=ON")
  endif()
else()
  message(STATUS "shoal: SHOAL_MPI=OFF: shoal tune runs as one process")
endif()
