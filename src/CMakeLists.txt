# The compiled adastab library. One folder per component of include/adastab/,
# one .cpp per header that has code to compile: the explicit double
# instantiations of the templates (declared `extern template` in the headers,
# so a consumer translation unit does not instantiate them again) and the
# double-only code. Each .cpp belongs to exactly one library target below; the
# folder decides it, except for the files whose third-party dependency puts them
# in an optional component (listed by name).
#
#   adastab::core        Eigen only: core, linalg, discretize, identify, estimate,
#                        control, baseline, tune, io, structures, simulate, and
#                        the plants that need nothing else (drill string,
#                        beam, oscillators)
#   adastab::hinf        Eigen only: the H-infinity norm and synthesis
#                        (linalg/hinf_norm, baseline/hinf), kept out of core
#                        because they are its two most expensive files to
#                        compile and most programs (the drill-string study
#                        among them) do not need them
#   adastab::sparse      + SuiteSparse CHOLMOD/UMFPACK (sparse frames, Kronecker solves)
#   adastab::optimize    + NLopt (optimal passive design, open-loop optimum)
#   adastab::simulation  + SUNDIALS CVODE (nonlinear plants)
#   adastab::registry    controllers by name (above control and baseline)
#   adastab::adastab     the building's plants (sparse frame, modal reduction,
#                        identification: SuiteSparse), and everything above
#
# Third-party headers are PRIVATE: only the files of this folder see them.

set(ADASTAB_HINF_SOURCES linalg/hinf_norm.cpp baseline/hinf.cpp)
set(ADASTAB_SPARSE_SOURCES
  structures/sparse_cholesky.cpp structures/modal.cpp structures/newmark.cpp)
set(ADASTAB_OPTIMIZE_SOURCES
  baseline/optimal_passive.cpp baseline/open_loop_optimal.cpp)
set(ADASTAB_SIMULATION_SOURCES
  simulate/cvode_integrator.cpp simulate/nonlinear_plant.cpp)

file(GLOB_RECURSE _all_sources CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR}
     ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
set(ADASTAB_CORE_SOURCES)
set(ADASTAB_REGISTRY_SOURCES)
set(ADASTAB_TOP_SOURCES)
foreach(src IN LISTS _all_sources)
  if(src IN_LIST ADASTAB_HINF_SOURCES OR src IN_LIST ADASTAB_SPARSE_SOURCES OR src IN_LIST ADASTAB_OPTIMIZE_SOURCES
     OR src IN_LIST ADASTAB_SIMULATION_SOURCES)
    continue()
  elseif(src MATCHES "^registry/")
    list(APPEND ADASTAB_REGISTRY_SOURCES ${src})
  elseif(src MATCHES "^plants/building20")
    list(APPEND ADASTAB_TOP_SOURCES ${src})
  else()
    list(APPEND ADASTAB_CORE_SOURCES ${src})
  endif()
endforeach()

# adastab_add_component(<name> SOURCES <files> PUBLIC <targets> PRIVATE <targets>)
function(adastab_add_component name)
  cmake_parse_arguments(arg "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  set(target adastab_${name})
  set(existing)
  foreach(s IN LISTS arg_SOURCES)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${s})
      list(APPEND existing ${CMAKE_CURRENT_SOURCE_DIR}/${s})
    endif()
  endforeach()
  if(NOT existing)
    message(FATAL_ERROR "adastab: component ${name} has no source file in src/")
  endif()
  add_library(${target} ${existing})
  add_library(adastab::${name} ALIAS ${target})
  set_target_properties(${target} PROPERTIES
    EXPORT_NAME ${name}
    OUTPUT_NAME adastab_${name}
    POSITION_INDEPENDENT_CODE ON
    VERSION ${PROJECT_VERSION}
    SOVERSION ${PROJECT_VERSION_MAJOR})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_link_libraries(${target} PUBLIC ${arg_PUBLIC} PRIVATE ${arg_PRIVATE})
endfunction()

adastab_add_component(core SOURCES ${ADASTAB_CORE_SOURCES} PUBLIC Eigen3::Eigen)
adastab_add_component(hinf SOURCES ${ADASTAB_HINF_SOURCES} PUBLIC adastab_core)
adastab_add_component(sparse SOURCES ${ADASTAB_SPARSE_SOURCES}
  PUBLIC adastab_core PRIVATE adastab_deps::cholmod adastab_deps::umfpack)
adastab_add_component(optimize SOURCES ${ADASTAB_OPTIMIZE_SOURCES}
  PUBLIC adastab_core PRIVATE NLopt::nlopt adastab_deps::umfpack)
adastab_add_component(simulation SOURCES ${ADASTAB_SIMULATION_SOURCES}
  PUBLIC adastab_core PRIVATE SUNDIALS::cvode_shared SUNDIALS::nvecserial_shared
         SUNDIALS::sunmatrixdense_shared SUNDIALS::sunlinsoldense_shared)
adastab_add_component(registry SOURCES ${ADASTAB_REGISTRY_SOURCES}
  PUBLIC adastab_core adastab_hinf adastab_optimize)
adastab_add_component(adastab SOURCES ${ADASTAB_TOP_SOURCES}
  PUBLIC adastab_core adastab_hinf adastab_sparse adastab_optimize adastab_simulation adastab_registry
  PRIVATE adastab_deps::cholmod adastab_deps::umfpack)
set_target_properties(adastab_adastab PROPERTIES OUTPUT_NAME adastab)

set(ADASTAB_LIBRARY_TARGETS adastab_core adastab_hinf adastab_sparse adastab_optimize adastab_simulation
    adastab_registry adastab_adastab PARENT_SCOPE)
