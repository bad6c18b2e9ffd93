# ctest registrations that run the study binaries themselves (issue 6, item 9):
# a short --quick --json run of each, and the exit status 2 on bad input.
# The physics assertions on the same study code are the GoogleTest suites
# tests/examples/test_damaged_oscillators_example.cpp, test_beam_example.cpp and
# test_building20_example.cpp.
#
# Include from examples/CMakeLists.txt after the example targets are defined
# (include(${CMAKE_CURRENT_SOURCE_DIR}/tests.cmake)); it does nothing unless
# the tests are built too.
if(NOT ADASTAB_BUILD_TESTS)
  return()
endif()

set(_adastab_example_out ${CMAKE_CURRENT_BINARY_DIR}/ctest_out)

# The diagnostics columns and fallback rates of a quick run's files
# (tests/examples/check_diagnostics.py), and every JSON name documented, after
# that run (a ctest fixture).
find_program(ADASTAB_PYTHON3 NAMES python3)
function(adastab_example_diagnostics_test study json folder prefix)
  if(NOT ADASTAB_PYTHON3)
    return()
  endif()
  set_tests_properties(example_${study}_quick PROPERTIES FIXTURES_SETUP ${study}_quick_files)
  add_test(NAME example_${study}_diagnostics
           COMMAND ${ADASTAB_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/examples/check_diagnostics.py ${json} ${folder} ${prefix})
  set_tests_properties(example_${study}_diagnostics PROPERTIES
    TIMEOUT 120 LABELS example FIXTURES_REQUIRED ${study}_quick_files)
  # Every name of the summary documented in docs/output_format.md (tests/docs/check_output_format.py).
  add_test(NAME example_${study}_json_documented
           COMMAND ${ADASTAB_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/docs/check_output_format.py
                   ${PROJECT_SOURCE_DIR}/docs/output_format.md ${study} ${json})
  set_tests_properties(example_${study}_json_documented PROPERTIES
    TIMEOUT 60 LABELS "example;docs" FIXTURES_REQUIRED ${study}_quick_files)
endfunction()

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
           COMMAND damaged_oscillators --quick --csv-stride 1 --out ${_adastab_example_out}/damaged_oscillators
                   --json ${_adastab_example_out}/damaged_oscillators.json)
  set_tests_properties(example_damaged_oscillators_quick PROPERTIES
    TIMEOUT 120 LABELS example
    PASS_REGULAR_EXPRESSION "post-damage cost cut by policy iteration vs lqr")
  set(_osc $<TARGET_FILE:damaged_oscillators>)
  adastab_example_diagnostics_test(damaged_oscillators ${_adastab_example_out}/damaged_oscillators.json
                                   ${_adastab_example_out}/damaged_oscillators oscillators_stiffness_loss_)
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
  adastab_example_diagnostics_test(beam_moving_load ${_adastab_example_out}/beam_moving_load.json
                                   ${_adastab_example_out}/beam_moving_load beam_)
  set(_beam $<TARGET_FILE:beam_moving_load>)
  adastab_example_exit_test(example_beam_moving_load_bad_h 2 ${_beam} --h -0.1)
  adastab_example_exit_test(example_beam_moving_load_bad_horizon 2 ${_beam} --horizon -5)
  adastab_example_exit_test(example_beam_moving_load_bad_scenario 2 ${_beam} --scenario constant_sped)
  adastab_example_exit_test(example_beam_moving_load_undamped_mode 2 ${_beam} --layout equidistant)
  adastab_example_exit_test(example_beam_moving_load_bad_folder 2 ${_beam} --out /proc/adastab/none)
endif()

if(TARGET building20)
  # 5 s of El Centro with the FE model as plant; ar_lqr_infinite, lqg, hinf
  # (effort-matched on the SM), uncontrolled: about 20-30 s.
  add_test(NAME example_building20_quick
           COMMAND building20 --quick --no-progress --out ${_adastab_example_out}/building20
                   --json ${_adastab_example_out}/building20.json)
  set_tests_properties(example_building20_quick PROPERTIES
    TIMEOUT 180 LABELS example
    PASS_REGULAR_EXPRESSION "lowest J_x\\(T\\) among ar_lqr_infinite, lqg, hinf: ar_lqr_infinite")
  adastab_example_diagnostics_test(building20 ${_adastab_example_out}/building20.json
                                   ${_adastab_example_out}/building20 building20_)
  # Faults of every kind on a short run (docs/reliability.md): the run completes
  # and every control is finite (check_diagnostics.py).
  add_test(NAME example_building20_faults_quick
           COMMAND building20 --quick --no-progress --effort-match thesis --controller ar_lqr_infinite,lqg,hinf
                   --fault sensor:y10:nan@1..2 --fault sensor:y3:stuck@2 --fault sensor:d1:bias=0.05@3
                   --fault sensor:y7:drift=0.01@1 --fault sensor:y12:noise=0.1@0.5..4
                   --fault actuator:u3:stuck@2 --fault actuator:u5:loss@1 --fault actuator:u7:gain=0.5@0
                   --fault actuator:u9:limit=0.001@0 --fault deadline:miss=0.1/2 --fault deadline:jitter=0.5
                   --out ${_adastab_example_out}/building20_faults --json ${_adastab_example_out}/building20_faults.json)
  set_tests_properties(example_building20_faults_quick PROPERTIES TIMEOUT 180 LABELS example
                       FIXTURES_SETUP building20_faults_files)
  if(ADASTAB_PYTHON3)
    add_test(NAME example_building20_faults_checked
             COMMAND ${ADASTAB_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/examples/check_diagnostics.py
                     ${_adastab_example_out}/building20_faults.json ${_adastab_example_out}/building20_faults building20_)
    set_tests_properties(example_building20_faults_checked PROPERTIES TIMEOUT 60 LABELS example
                         FIXTURES_REQUIRED building20_faults_files)
  endif()
  set(_b20 $<TARGET_FILE:building20>)
  adastab_example_exit_test(example_building20_bad_h 2 ${_b20} --h 0)
  adastab_example_exit_test(example_building20_bad_S 2 ${_b20} --S 5)
  adastab_example_exit_test(example_building20_bad_horizon 2 ${_b20} --horizon -1)
  adastab_example_exit_test(example_building20_bad_duration 2 ${_b20} --duration -3)
  adastab_example_exit_test(example_building20_bad_scenario 2 ${_b20} --scenario el_centr)
  adastab_example_exit_test(example_building20_bad_controller 2 ${_b20} --controller ar_lqr,lqg)
  adastab_example_exit_test(example_building20_bad_sm 2 ${_b20} --sm ansys)
  adastab_example_exit_test(example_building20_exact_state_needs_sm 2 ${_b20} --state exact)
  adastab_example_exit_test(example_building20_bad_ar_refine 2 ${_b20} --ar-refine maybe)
  adastab_example_exit_test(example_building20_bad_record 2 ${_b20} --scenario record --record /nonexistent/record.csv)
  adastab_example_exit_test(example_building20_bad_folder 2 ${_b20} --out /proc/adastab/none)
endif()
