# ctest registrations that run the study binaries themselves (issue 6, item 9):
# a short --quick --json run of each, and the exit status 2 on bad input.
# The physics assertions on the same study code are the GoogleTest suites
# tests/examples/test_damaged_oscillators_example.cpp and test_beam_example.cpp.
#
# Include from examples/CMakeLists.txt after the example targets are defined
# (include(${CMAKE_CURRENT_SOURCE_DIR}/tests.cmake)); it does nothing unless
# the tests are built too.
if(NOT ADASTAB_BUILD_TESTS)
  return()
endif()

set(_adastab_example_out ${CMAKE_CURRENT_BINARY_DIR}/ctest_out)

# Runs `cmd...`; passes only when the exit status equals `code`.
function(adastab_example_exit_test name code)
  set(cmd)
  foreach(a IN LISTS ARGN)
    string(APPEND cmd " \"${a}\"")
  endforeach()
  add_test(NAME ${name} COMMAND sh -c "${cmd} >/dev/null 2>&1; test $? -eq ${code}")
  set_tests_properties(${name} PROPERTIES TIMEOUT 60 LABELS example)
endfunction()

if(TARGET damaged_oscillators)
  add_test(NAME example_damaged_oscillators_quick
           COMMAND damaged_oscillators --quick --out ${_adastab_example_out}/damaged_oscillators
                   --json ${_adastab_example_out}/damaged_oscillators.json)
  set_tests_properties(example_damaged_oscillators_quick PROPERTIES
    TIMEOUT 120 LABELS example
    PASS_REGULAR_EXPRESSION "post-damage cost cut by policy iteration vs lqr")
  set(_osc $<TARGET_FILE:damaged_oscillators>)
  adastab_example_exit_test(example_damaged_oscillators_bad_h 2 ${_osc} --h 0)
  adastab_example_exit_test(example_damaged_oscillators_bad_horizon 2 ${_osc} --Ts 30 --T-end -1)
  adastab_example_exit_test(example_damaged_oscillators_bad_controller 2 ${_osc} --controller lqr,nonsense)
  adastab_example_exit_test(example_damaged_oscillators_bad_folder 2 ${_osc} --out /proc/adastab/none)
endif()

if(TARGET beam_moving_load)
  add_test(NAME example_beam_moving_load_quick
           COMMAND beam_moving_load --quick --out ${_adastab_example_out}/beam_moving_load
                   --json ${_adastab_example_out}/beam_moving_load.json)
  set_tests_properties(example_beam_moving_load_quick PROPERTIES
    TIMEOUT 300 LABELS example
    PASS_REGULAR_EXPRESSION "Table 5.14")
  set(_beam $<TARGET_FILE:beam_moving_load>)
  adastab_example_exit_test(example_beam_moving_load_bad_h 2 ${_beam} --h -0.1)
  adastab_example_exit_test(example_beam_moving_load_bad_horizon 2 ${_beam} --horizon -5)
  adastab_example_exit_test(example_beam_moving_load_bad_scenario 2 ${_beam} --scenario constant_sped)
  adastab_example_exit_test(example_beam_moving_load_undamped_mode 2 ${_beam} --layout equidistant)
  adastab_example_exit_test(example_beam_moving_load_bad_folder 2 ${_beam} --out /proc/adastab/none)
endif()
