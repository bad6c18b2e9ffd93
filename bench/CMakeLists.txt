# One Google Benchmark executable per bench/bench_*.cpp.
find_package(benchmark REQUIRED)
file(GLOB ADASTAB_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src IN LISTS ADASTAB_BENCH_SOURCES)
  get_filename_component(stem ${src} NAME_WE)
  add_executable(${stem} ${src})
  target_link_libraries(${stem} PRIVATE adastab::adastab benchmark::benchmark_main)
  target_include_directories(${stem} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
endforeach()
