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

# --- adastab::core: header-only numerical core --------------------------------
add_library(adastab_core INTERFACE)
add_library(adastab::core ALIAS adastab_core)
set_target_properties(adastab_core PROPERTIES EXPORT_NAME core)
target_include_directories(adastab_core INTERFACE
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(adastab_core INTERFACE Eigen3::Eigen)
target_compile_features(adastab_core INTERFACE cxx_std_17)

# --- adastab::adastab: what consumers link ------------------------------------
add_library(adastab_adastab INTERFACE)
add_library(adastab::adastab ALIAS adastab_adastab)
set_target_properties(adastab_adastab PROPERTIES EXPORT_NAME adastab)
target_link_libraries(adastab_adastab INTERFACE adastab_core)

# --- install and package ------------------------------------------------------
install(DIRECTORY include/adastab DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS adastab_core adastab_adastab EXPORT adastabTargets)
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
