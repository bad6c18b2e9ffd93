# One executable per examples/*.cpp. The studies take their options through
# CLI11 and write their --json summaries with nlohmann_json (both Debian
# header-only packages). Shared example code lives in examples/common/.
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)

# The four studies and their shared output/CLI frame, compiled once
# (examples/common/*.cpp; the headers there hold only declarations): the
# study binaries and tests/examples link this library. The building study is
# split over several translation units so that the cores share it. Not
# installed.
file(GLOB ADASTAB_STUDY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/common/*.cpp)
add_library(adastab_studies STATIC ${ADASTAB_STUDY_SOURCES})
target_link_libraries(adastab_studies PUBLIC adastab::adastab CLI11::CLI11 nlohmann_json::nlohmann_json)
target_include_directories(adastab_studies PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# default_data_dir() (building20_study_setup.cpp) finds data/ in the source tree.
target_compile_definitions(adastab_studies PRIVATE ADASTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

file(GLOB ADASTAB_EXAMPLE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(src IN LISTS ADASTAB_EXAMPLE_SOURCES)
  get_filename_component(stem ${src} NAME_WE)
  add_executable(${stem} ${src})
  # A binary that includes examples/common/ links the studies library; the
  # others (lqr_demo, ...) only the public adastab library.
  file(READ ${src} _example_text)
  if(_example_text MATCHES "#include \"common/")
    target_link_libraries(${stem} PRIVATE adastab_studies)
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
