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

# Build flags: the library and everything built here share CMAKE_BUILD_TYPE's
# flags (the presets choose them; docs/benchmarks.md, "Build", has the -O2 /
# -O3 measurement). Static by default; BUILD_SHARED_LIBS=ON gives shared ones.
option(BUILD_SHARED_LIBS "Build the adastab libraries as shared libraries" OFF)

configure_file(cmake/version.hpp.in ${PROJECT_BINARY_DIR}/include/adastab/version.hpp @ONLY)
add_subdirectory(src)
target_include_directories(adastab_core PUBLIC $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/include>)

# --- install and package ------------------------------------------------------
install(DIRECTORY include/adastab DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES ${PROJECT_BINARY_DIR}/include/adastab/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/adastab)
install(TARGETS ${ADASTAB_LIBRARY_TARGETS} EXPORT adastabTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
set(ADASTAB_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/adastab)
install(EXPORT adastabTargets NAMESPACE adastab:: DESTINATION ${ADASTAB_CMAKE_DIR})
configure_package_config_file(cmake/adastabConfig.cmake.in
  ${PROJECT_BINARY_DIR}/adastabConfig.cmake INSTALL_DESTINATION ${ADASTAB_CMAKE_DIR})
# The package holds compiled libraries: the version file rejects a consumer
# built for another architecture (32/64-bit).
write_basic_package_version_file(${PROJECT_BINARY_DIR}/adastabConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/adastabConfig.cmake
              ${PROJECT_BINARY_DIR}/adastabConfigVersion.cmake
              cmake/AdastabEigen.cmake
              cmake/AdastabDependencies.cmake
        DESTINATION ${ADASTAB_CMAKE_DIR})

if(ADASTAB_BUILD_TESTS)
  enable_testing()
endif()
# The examples come first: the studies library (adastab_studies) they define
# is linked by tests/examples.
if(ADASTAB_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(ADASTAB_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(ADASTAB_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
