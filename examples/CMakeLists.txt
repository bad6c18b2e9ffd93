# One executable per examples/*.cpp. The studies take their options through
# CLI11 and write their --json summaries with nlohmann_json (both Debian
# header-only packages). Shared example code lives in examples/common/.
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)

# The four studies and their shared output/CLI frame, compiled once
# (examples/common/*.cpp; the headers there hold only declarations): one static
# library per study, each linking only the adastab components it uses, so that
# scripts/demo can build and run the first study before the rest is compiled.
# adastab_studies gathers them for tests/examples. The building study is split
# over several translation units so that the cores share it. Not installed.
add_library(adastab_study_frame STATIC common/study_output.cpp common/study_main.cpp)
target_link_libraries(adastab_study_frame PUBLIC adastab::core CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(adastab_study_frame PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

# adastab_add_study(<name> <component>... SOURCES <files>)
function(adastab_add_study name)
  cmake_parse_arguments(arg "" "" "SOURCES" ${ARGN})
  add_library(adastab_study_${name} STATIC ${arg_SOURCES})
  target_link_libraries(adastab_study_${name} PUBLIC adastab_study_frame ${arg_UNPARSED_ARGUMENTS})
endfunction()
adastab_add_study(drill_string adastab::simulation SOURCES common/drill_string_study.cpp)
adastab_add_study(building20 adastab::adastab SOURCES
  common/building20_study_controllers.cpp common/building20_study_output.cpp
  common/building20_study_runs.cpp common/building20_study_setup.cpp)
adastab_add_study(beam adastab::simulation adastab::optimize SOURCES common/beam_study.cpp)
adastab_add_study(oscillators adastab::core SOURCES common/oscillators_study.cpp)
# default_data_dir() (building20_study_setup.cpp) finds data/ in the source tree.
target_compile_definitions(adastab_study_building20 PRIVATE ADASTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# Every example-side source file must belong to one study library.
file(GLOB _study_sources CONFIGURE_DEPENDS RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cpp)
foreach(src IN LISTS _study_sources)
  set(_owned FALSE)
  foreach(t adastab_study_frame adastab_study_drill_string adastab_study_building20 adastab_study_beam
            adastab_study_oscillators)
    get_target_property(_srcs ${t} SOURCES)
    if(src IN_LIST _srcs)
      set(_owned TRUE)
    endif()
  endforeach()
  if(NOT _owned)
    message(FATAL_ERROR "examples/${src} belongs to no study library (examples/CMakeLists.txt)")
  endif()
endforeach()

add_library(adastab_studies INTERFACE)
target_link_libraries(adastab_studies INTERFACE adastab_study_drill_string adastab_study_building20
                      adastab_study_beam adastab_study_oscillators)

# What each example binary links (a study binary's file name is the study's
# name; adastab-examples runs them and needs only the frame); any other
# example links the whole library.
set(ADASTAB_EXAMPLE_LIBRARIES_drill_string adastab_study_drill_string)
set(ADASTAB_EXAMPLE_LIBRARIES_building20 adastab_study_building20)
set(ADASTAB_EXAMPLE_LIBRARIES_beam_moving_load adastab_study_beam)
set(ADASTAB_EXAMPLE_LIBRARIES_damaged_oscillators adastab_study_oscillators)
set(ADASTAB_EXAMPLE_LIBRARIES_adastab-examples adastab_study_frame)
set(ADASTAB_EXAMPLE_LIBRARIES_own_plant adastab_study_frame adastab::adastab)
set(ADASTAB_EXAMPLE_LIBRARIES_lqr_demo adastab::core)

file(GLOB ADASTAB_EXAMPLE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src IN LISTS ADASTAB_EXAMPLE_SOURCES)
  get_filename_component(stem ${src} NAME_WE)
  add_executable(${stem} ${src})
  if(DEFINED ADASTAB_EXAMPLE_LIBRARIES_${stem})
    target_link_libraries(${stem} PRIVATE ${ADASTAB_EXAMPLE_LIBRARIES_${stem}})
  else()
    target_link_libraries(${stem} PRIVATE adastab::adastab CLI11::CLI11 nlohmann_json::nlohmann_json)
  endif()
  target_include_directories(${stem} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${stem} PRIVATE ADASTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

# The tutorial's example (docs/tutorial.md) is a test too: it must build
# against the public headers and its physics check must hold.
if(ADASTAB_BUILD_TESTS AND TARGET own_plant)
  add_test(NAME example.own_plant COMMAND own_plant --check --out ${CMAKE_CURRENT_BINARY_DIR}/own_plant_out)
  set_tests_properties(example.own_plant PROPERTIES PASS_REGULAR_EXPRESSION "check passed" TIMEOUT 300)
endif()

# ctest cases that run the study binaries (--quick --json, --help, bad input).
if(ADASTAB_BUILD_TESTS)
  foreach(f tests_drill_string.cmake tests.cmake)
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${f})
      include(${CMAKE_CURRENT_SOURCE_DIR}/${f})
    endif()
  endforeach()
endif()

# `adastab-studies` builds every example binary in one make invocation (so
# that -j N compiles them in parallel); scripts/demo builds it.
add_custom_target(adastab-studies)
foreach(src IN LISTS ADASTAB_EXAMPLE_SOURCES)
  get_filename_component(stem ${src} NAME_WE)
  add_dependencies(adastab-studies ${stem})
endforeach()
