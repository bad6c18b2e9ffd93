# The third-party libraries behind adastab's optional components, found the
# same way at build time and by the installed config (find_dependency when
# called from adastabConfig.cmake). Every one is a Debian 12 package
# (scripts/deps installs them).
#
#   adastab::sparse      SuiteSparse CHOLMOD + UMFPACK (libsuitesparse-dev 5.12 ships no
#                        CMake config: imported targets are made here)
#   adastab::optimize    NLopt (libnlopt-cxx-dev, CMake config NLopt::nlopt)
#   adastab::simulation  SUNDIALS CVODE (libsundials-dev, CMake config SUNDIALS::*)
include_guard(GLOBAL)

macro(_adastab_find_package)
  if(COMMAND find_dependency)
    find_dependency(${ARGN})
  else()
    find_package(${ARGN} REQUIRED)
  endif()
endmacro()

# --- SuiteSparse ---------------------------------------------------------------
if(NOT TARGET adastab_deps::cholmod)
  find_path(ADASTAB_SUITESPARSE_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
  find_library(ADASTAB_CHOLMOD_LIBRARY cholmod)
  find_library(ADASTAB_UMFPACK_LIBRARY umfpack)
  find_library(ADASTAB_AMD_LIBRARY amd)
  find_library(ADASTAB_COLAMD_LIBRARY colamd)
  find_library(ADASTAB_SUITESPARSECONFIG_LIBRARY suitesparseconfig)
  foreach(_v ADASTAB_SUITESPARSE_INCLUDE_DIR ADASTAB_CHOLMOD_LIBRARY ADASTAB_UMFPACK_LIBRARY
             ADASTAB_AMD_LIBRARY ADASTAB_COLAMD_LIBRARY ADASTAB_SUITESPARSECONFIG_LIBRARY)
    if(NOT ${_v})
      message(FATAL_ERROR "adastab: SuiteSparse not found (${_v}); install libsuitesparse-dev (scripts/deps)")
    endif()
  endforeach()
  add_library(adastab_deps::suitesparseconfig UNKNOWN IMPORTED)
  set_target_properties(adastab_deps::suitesparseconfig PROPERTIES
    IMPORTED_LOCATION ${ADASTAB_SUITESPARSECONFIG_LIBRARY}
    INTERFACE_INCLUDE_DIRECTORIES ${ADASTAB_SUITESPARSE_INCLUDE_DIR})
  foreach(_lib amd colamd cholmod umfpack)
    string(TOUPPER ${_lib} _LIB)
    add_library(adastab_deps::${_lib} UNKNOWN IMPORTED)
    set_target_properties(adastab_deps::${_lib} PROPERTIES
      IMPORTED_LOCATION ${ADASTAB_${_LIB}_LIBRARY}
      INTERFACE_INCLUDE_DIRECTORIES ${ADASTAB_SUITESPARSE_INCLUDE_DIR}
      INTERFACE_LINK_LIBRARIES adastab_deps::suitesparseconfig)
  endforeach()
  set_property(TARGET adastab_deps::cholmod APPEND PROPERTY INTERFACE_LINK_LIBRARIES
    adastab_deps::amd adastab_deps::colamd)
  set_property(TARGET adastab_deps::umfpack APPEND PROPERTY INTERFACE_LINK_LIBRARIES
    adastab_deps::cholmod adastab_deps::amd)
endif()

# --- NLopt ----------------------------------------------------------------------
if(NOT TARGET NLopt::nlopt)
  _adastab_find_package(NLopt CONFIG)
endif()

# --- SUNDIALS ------------------------------------------------------------------
if(NOT TARGET SUNDIALS::cvode_shared)
  _adastab_find_package(SUNDIALS CONFIG)
endif()
