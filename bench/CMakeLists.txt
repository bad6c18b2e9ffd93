# One Google Benchmark executable per bench/bench_*.cpp.
find_package(benchmark REQUIRED)
file(GLOB ADASTAB_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src IN LISTS ADASTAB_BENCH_SOURCES)
  get_filename_component(stem ${src} NAME_WE)
  add_executable(${stem} ${src})
  target_link_libraries(${stem} PRIVATE adastab::adastab benchmark::benchmark_main)
  target_include_directories(${stem} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
endforeach()

# adastab_bench: every controller update benchmark in one executable, named
# <Controller>/<Structured|Naive>/<n>/<m>/<n_z>[/<i_T>] so scripts can filter.
file(GLOB ADASTAB_CONTROLLER_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/controllers/*.cpp)
if(ADASTAB_CONTROLLER_BENCH_SOURCES)
  add_executable(adastab_bench ${ADASTAB_CONTROLLER_BENCH_SOURCES})
  target_link_libraries(adastab_bench PRIVATE adastab::adastab benchmark::benchmark_main)
  target_include_directories(adastab_bench PRIVATE ${PROJECT_SOURCE_DIR}/tests)
endif()

# The building study's benchmark reads data/ (benchmark20/, earthquakes/).
if(TARGET bench_building20)
  target_compile_definitions(bench_building20 PRIVATE ADASTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
