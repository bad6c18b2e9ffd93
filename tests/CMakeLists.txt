# One GoogleTest executable per tests/<component>/test_*.cpp; each is named
# test_<component>_<file> and its cases are registered with ctest.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB ADASTAB_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp)
foreach(src IN LISTS ADASTAB_TEST_SOURCES)
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(component ${dir} NAME)
  get_filename_component(stem ${src} NAME_WE)
  set(exe ${stem})
  string(REGEX REPLACE "^test_" "test_${component}_" exe ${stem})
  add_executable(${exe} ${src})
  target_link_libraries(${exe} PRIVATE adastab::adastab GTest::gtest_main)
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${exe} PRIVATE ADASTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${exe} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

add_subdirectory(package)
