cmake_minimum_required(VERSION 3.25)
project(adastab VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Adaptive stabilisation of vibrating structures and machines")

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

option(ADASTAB_BUILD_TESTS "Build the GoogleTest suites" ${PROJECT_IS_TOP_LEVEL})
option(ADASTAB_BUILD_EXAMPLES "Build the example binaries" ${PROJECT_IS_TOP_LEVEL})
option(ADASTAB_BUILD_BENCHMARKS "Build the Google Benchmark executables" OFF)

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(AdastabEigen)   # finds Eigen3 without pinning a 3.x version, checks >= 3.4
include(AdastabDependencies)  # SuiteSparse, NLopt, SUNDIALS for the components below

# --- adastab::core: header-only numerical core --------------------------------
add_library(adastab_core INTERFACE)
add_library(adastab::core ALIAS adastab_core)
set_target_properties(adastab_core PROPERTIES EXPORT_NAME core)
target_include_directories(adastab_core INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(adastab_core INTERFACE Eigen3::Eigen)
target_compile_features(adastab_core INTERFACE cxx_std_17)

# --- components with a third-party dependency (still header-only) -------------
# adastab::sparse: the sparse finite-element frame and sparse Kronecker solves
# (Eigen's CholmodSupport / UmfPackSupport).
add_library(adastab_sparse INTERFACE)
add_library(adastab::sparse ALIAS adastab_sparse)
set_target_properties(adastab_sparse PROPERTIES EXPORT_NAME sparse)
target_link_libraries(adastab_sparse INTERFACE adastab_core adastab_deps::cholmod adastab_deps::umfpack)
# adastab::optimize: NLopt-based designs (optimal passive, open-loop optimum).
add_library(adastab_optimize INTERFACE)
add_library(adastab::optimize ALIAS adastab_optimize)
set_target_properties(adastab_optimize PROPERTIES EXPORT_NAME optimize)
target_link_libraries(adastab_optimize INTERFACE adastab_core NLopt::nlopt)
# adastab::simulation: the sampled-data engine; CVODE for nonlinear plants.
add_library(adastab_simulation INTERFACE)
add_library(adastab::simulation ALIAS adastab_simulation)
set_target_properties(adastab_simulation PROPERTIES EXPORT_NAME simulation)
target_link_libraries(adastab_simulation INTERFACE adastab_core
  SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared SUNDIALS::sunmatrixdense_shared
  SUNDIALS::sunlinsoldense_shared)

# --- adastab::adastab: what consumers link (every component) -------------------
add_library(adastab_adastab INTERFACE)
add_library(adastab::adastab ALIAS adastab_adastab)
set_target_properties(adastab_adastab PROPERTIES EXPORT_NAME adastab)
target_link_libraries(adastab_adastab INTERFACE adastab_core adastab_sparse adastab_optimize
  adastab_simulation)

# --- install and package ------------------------------------------------------
install(DIRECTORY include/adastab DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS adastab_core adastab_sparse adastab_optimize adastab_simulation adastab_adastab
        EXPORT adastabTargets)
set(ADASTAB_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/adastab)
install(EXPORT adastabTargets NAMESPACE adastab:: DESTINATION ${ADASTAB_CMAKE_DIR})
configure_package_config_file(cmake/adastabConfig.cmake.in
  ${PROJECT_BINARY_DIR}/adastabConfig.cmake INSTALL_DESTINATION ${ADASTAB_CMAKE_DIR})
# The installed part is header-only: the version file must not reject a consumer
# built for another architecture (32/64-bit).
write_basic_package_version_file(${PROJECT_BINARY_DIR}/adastabConfigVersion.cmake
  COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
install(FILES ${PROJECT_BINARY_DIR}/adastabConfig.cmake
              ${PROJECT_BINARY_DIR}/adastabConfigVersion.cmake
              cmake/AdastabEigen.cmake
              cmake/AdastabDependencies.cmake
        DESTINATION ${ADASTAB_CMAKE_DIR})

if(ADASTAB_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(ADASTAB_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(ADASTAB_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
