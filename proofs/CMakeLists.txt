# shoal::proofs: the thesis's propositions as certificates, on a sound interval scalar
# (proofs/interval). Arb (Debian libflint-arb-dev) is private to this folder: no public
# header includes arb.h.
include(GNUInstallDirs)
find_path(SHOAL_ARB_INCLUDE_DIR arb.h PATH_SUFFIXES flint arb DOC "Directory of Arb's arb.h")
find_library(SHOAL_ARB_LIBRARY NAMES flint-arb arb DOC "Arb (libflint-arb)")
find_library(SHOAL_FLINT_LIBRARY NAMES flint DOC "FLINT")
if(NOT SHOAL_ARB_INCLUDE_DIR OR NOT SHOAL_ARB_LIBRARY OR NOT SHOAL_FLINT_LIBRARY)
  message(FATAL_ERROR "Arb not found (arb.h: '${SHOAL_ARB_INCLUDE_DIR}', library: "
                      "'${SHOAL_ARB_LIBRARY}', flint: '${SHOAL_FLINT_LIBRARY}'). "
                      "Install the Debian package libflint-arb-dev (make deps).")
endif()

add_library(shoal_proofs
  interval/interval.cc
  certificate.cc
  observer_cert.cc
  prop42.cc
  prop46.cc
  closed_loop.cc
  sampled_heading.cc
  recheck.cc
  sha256.cc
  versions.cc
)
add_library(shoal::proofs ALIAS shoal_proofs)
set_target_properties(shoal_proofs PROPERTIES EXPORT_NAME proofs OUTPUT_NAME shoal_proofs)
target_compile_features(shoal_proofs PUBLIC cxx_std_20)
target_include_directories(shoal_proofs PRIVATE ${SHOAL_ARB_INCLUDE_DIR})
target_link_libraries(shoal_proofs
  PUBLIC shoal_core
  PRIVATE $<BUILD_INTERFACE:shoal_warnings> nlohmann_json::nlohmann_json ${SHOAL_ARB_LIBRARY} ${SHOAL_FLINT_LIBRARY})

install(TARGETS shoal_proofs EXPORT shoalTargets)
# Public headers only: obligation_helpers.h is internal to proofs/.
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/shoal/proofs
        FILES_MATCHING PATTERN "*.h" PATTERN "obligation_helpers.h" EXCLUDE PATTERN "cover.h" EXCLUDE)

# shoal::checker: the independent checkers of Prop. 4.2 and observer (5.27) certificates
# (proofs/checker/checker.h).
# It shares no code with shoal_proofs: its own JSON reading, MPFI (Debian libmpfi-dev) on MPFR
# for the intervals, the obligation written from the thesis's statement.
find_path(SHOAL_MPFI_INCLUDE_DIR mpfi.h)
find_library(SHOAL_MPFI_LIBRARY NAMES mpfi)
find_library(SHOAL_CHECKER_MPFR_LIBRARY NAMES mpfr)
find_library(SHOAL_CHECKER_GMP_LIBRARY NAMES gmp)
if(NOT SHOAL_MPFI_INCLUDE_DIR OR NOT SHOAL_MPFI_LIBRARY OR NOT SHOAL_CHECKER_MPFR_LIBRARY OR NOT SHOAL_CHECKER_GMP_LIBRARY)
  message(FATAL_ERROR "MPFI or MPFR not found: install the Debian packages libmpfi-dev and libmpfr-dev (make deps).")
endif()
add_library(shoal_checker checker/checker.cc checker/observer_checker.cc checker/prop46_checker.cc checker/closed_loop_checker.cc checker/cover.cc checker/coq_export.cc)
add_library(shoal::checker ALIAS shoal_checker)
set_target_properties(shoal_checker PROPERTIES EXPORT_NAME checker OUTPUT_NAME shoal_checker)
target_compile_features(shoal_checker PUBLIC cxx_std_20)
target_include_directories(shoal_checker PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/shoal> PRIVATE ${SHOAL_MPFI_INCLUDE_DIR})
target_link_libraries(shoal_checker
  PRIVATE $<BUILD_INTERFACE:shoal_warnings> nlohmann_json::nlohmann_json Eigen3::Eigen ${SHOAL_MPFI_LIBRARY}
          ${SHOAL_CHECKER_MPFR_LIBRARY} ${SHOAL_CHECKER_GMP_LIBRARY})
install(TARGETS shoal_checker EXPORT shoalTargets)
