# Outside projects built against the installed adastab package, one per
# component, each linking only that component and calling something real of
# it. The core consumer also proves that a program linking adastab::core
# reaches no SuiteSparse, NLopt or SUNDIALS header (check_core_headers.cmake
# over the compiler's dependency list).
cmake_minimum_required(VERSION 3.25)
project(adastab_consumer LANGUAGES CXX)
find_package(adastab 0.1 CONFIG REQUIRED COMPONENTS core hinf sparse optimize simulation registry)

add_executable(consumer_core core.cpp)
target_link_libraries(consumer_core PRIVATE adastab::core)
add_executable(consumer_hinf hinf.cpp)
target_link_libraries(consumer_hinf PRIVATE adastab::hinf)
add_executable(consumer_sparse sparse.cpp)
target_link_libraries(consumer_sparse PRIVATE adastab::sparse)
add_executable(consumer_optimize optimize.cpp)
target_link_libraries(consumer_optimize PRIVATE adastab::optimize)
add_executable(consumer_simulation simulation.cpp)
target_link_libraries(consumer_simulation PRIVATE adastab::simulation)
add_executable(consumer full.cpp)
target_link_libraries(consumer PRIVATE adastab::adastab)

# The headers a consumer_core translation unit reaches, with exactly the
# include directories adastab::core gives it (its own and Eigen's).
set(_inc "$<TARGET_PROPERTY:adastab::core,INTERFACE_INCLUDE_DIRECTORIES>;$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>")
add_custom_command(OUTPUT core_headers.txt
  COMMAND ${CMAKE_CXX_COMPILER} -std=c++17 -M "-I$<JOIN:${_inc},;-I>"
          ${CMAKE_CURRENT_SOURCE_DIR}/core.cpp -MF core_headers.txt
  COMMAND ${CMAKE_COMMAND} -DDEPS=core_headers.txt "-DINCLUDES=${_inc}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/check_core_headers.cmake
  DEPENDS core.cpp check_core_headers.cmake COMMAND_EXPAND_LISTS VERBATIM)
add_custom_target(core_headers_check ALL DEPENDS core_headers.txt)
