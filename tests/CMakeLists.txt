# One GoogleTest executable per component: tests/<component>/test_*.cpp build
# test_<component>, whose cases are registered with ctest as
# <Suite>.<Case>. Every executable links the process-wide allocation counter
# (support/allocation_counter.cpp: the C allocator interposed, so that an
# allocation inside the compiled library is seen too).
find_package(GTest REQUIRED)
include(GoogleTest)

add_library(adastab_test_support OBJECT support/allocation_counter.cpp)
target_include_directories(adastab_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(adastab_test_support PUBLIC GTest::gtest)
# C++17 stated, not left to the compiler's default (g++ 12 defaults to it, clang++ 14 does not).
target_compile_features(adastab_test_support PUBLIC cxx_std_17)

# The linalg solvers for long double and float, compiled once (two files, so
# both cores share them) instead of in every test file that runs them: the test
# files include support/linalg_scalars.hpp, which declares them extern.
# test_care.cpp alone compiled for 269 s with its own copies, 37 s without.
# Only adastab::core is linked: the H-infinity norm's bodies come from its
# header, so the core-only tests (scripts/test's sanitizer stage) still build
# no other library.
add_library(adastab_test_linalg_scalars STATIC
  support/linalg_scalars_long_double.cpp support/linalg_scalars_float.cpp)
target_include_directories(adastab_test_linalg_scalars PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(adastab_test_linalg_scalars PUBLIC adastab::core)

file(GLOB ADASTAB_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/test_*.cpp)
set(ADASTAB_TEST_COMPONENTS)
foreach(src IN LISTS ADASTAB_TEST_SOURCES)
  get_filename_component(dir ${src} DIRECTORY)
  get_filename_component(component ${dir} NAME)
  list(APPEND ADASTAB_TEST_COMPONENTS ${component})
  list(APPEND ADASTAB_TEST_SOURCES_${component} ${src})
endforeach()
list(REMOVE_DUPLICATES ADASTAB_TEST_COMPONENTS)
# tests/examples test the studies library, which exists only with the examples.
if(NOT TARGET adastab_studies)
  list(REMOVE_ITEM ADASTAB_TEST_COMPONENTS examples)
endif()

set(ADASTAB_TEST_OPTIMIZATION -O1 CACHE STRING
    "Optimisation flag of the test executables' own code in optimised builds (the library keeps the build's flags)")
set(ADASTAB_CORE_TEST_COMPONENTS core linalg discretize identify estimate control tune io)
foreach(component IN LISTS ADASTAB_TEST_COMPONENTS)
  set(exe test_${component})
  add_executable(${exe} ${ADASTAB_TEST_SOURCES_${component}})
  # The counter's object must be in the executable itself (a definition of
  # malloc in the executable is what interposes libc's), hence the object
  # library's sources rather than a plain archive member nobody references.
  target_sources(${exe} PRIVATE $<TARGET_OBJECTS:adastab_test_support>)
  # A component's tests link the smallest library that has it: the Eigen-only
  # components link adastab::core alone (linalg adds adastab::hinf) (so that the sanitizer stage of
  # scripts/test builds only that library for them), the rest everything.
  if(component IN_LIST ADASTAB_CORE_TEST_COMPONENTS)
    target_link_libraries(${exe} PRIVATE adastab::core GTest::gtest_main)
    if(component STREQUAL "linalg")
      target_link_libraries(${exe} PRIVATE adastab::hinf)  # test_hinf_norm.cpp
    endif()
  else()
    target_link_libraries(${exe} PRIVATE adastab::adastab GTest::gtest_main)
  endif()
  target_link_libraries(${exe} PRIVATE adastab_test_linalg_scalars)
  target_include_directories(${exe} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${exe} PRIVATE ADASTAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Optimised builds compile the tests at ADASTAB_TEST_OPTIMIZATION (-O1 by
  # default): the code under test is the library, compiled with the build's own
  # flags; the tests' own code is oracles and assertions, and -O3 on it cost a
  # quarter more compile time for nothing a test measures (docs/benchmarks.md,
  # "Build").
  target_compile_options(${exe} PRIVATE $<$<NOT:$<CONFIG:Debug>>:${ADASTAB_TEST_OPTIMIZATION}>)
  gtest_discover_tests(${exe} DISCOVERY_TIMEOUT 120 PROPERTIES TIMEOUT 600 LABELS ${component})
endforeach()

target_compile_options(adastab_test_linalg_scalars PRIVATE $<$<NOT:$<CONFIG:Debug>>:${ADASTAB_TEST_OPTIMIZATION}>)

# The instantiations for float and long double compile without optimisation:
# they check that the templates compile and run for other scalar types, and at
# -O3 they were the largest part of the test build (tests/scalar_types/).
if(TARGET test_scalar_types)
  target_compile_options(test_scalar_types PRIVATE -O0)
endif()

# The studies' tests link the studies library (examples/common).
if(TARGET test_examples)
  target_link_libraries(test_examples PRIVATE adastab_studies)
endif()

add_subdirectory(package)

# No file refers a reader to notes that are not in the repository (tests/docs/check_self_contained.cmake).
add_test(NAME docs.self_contained
         COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/docs/check_self_contained.cmake)
set_tests_properties(docs.self_contained PROPERTIES LABELS docs)

# test_open_loop_optimal compares a result code with NLopt's own enum.
if(TARGET test_baseline)
  target_link_libraries(test_baseline PRIVATE NLopt::nlopt)
endif()
