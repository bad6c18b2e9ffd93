# ctest cases that run the `drill_string` example binary (issue 6, items 8-9):
# the --quick --json run, --help, and every documented bad input (exit code 2
# with a message naming the problem).
#
# Two modes in one file:
#  * include()d from examples/CMakeLists.txt after the executables exist
#        include(${CMAKE_CURRENT_SOURCE_DIR}/tests_drill_string.cmake)
#    it registers the tests below (nothing unless ADASTAB_BUILD_TESTS is on and
#    the drill_string target exists);
#  * run as a script (cmake -DEXE=.. -DARGS=a|b|c -DEXPECT_RC=.. -DEXPECT_TEXT=..
#    -P tests_drill_string.cmake): runs EXE with the |-separated ARGS and fails
#    unless the exit code is EXPECT_RC and the output contains EXPECT_TEXT
#    (and, with EXPECT_FILE, that file exists and contains every |-separated
#    EXPECT_FILE_TEXT).
if(CMAKE_SCRIPT_MODE_FILE)
  string(REPLACE "|" ";" args "${ARGS}")
  execute_process(COMMAND ${EXE} ${args} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL EXPECT_RC)
    message(FATAL_ERROR "exit code ${rc}, expected ${EXPECT_RC}\nstdout:\n${out}\nstderr:\n${err}")
  endif()
  if(DEFINED EXPECT_TEXT AND NOT EXPECT_TEXT STREQUAL "")
    string(FIND "${out}${err}" "${EXPECT_TEXT}" pos)
    if(pos EQUAL -1)
      message(FATAL_ERROR "output lacks '${EXPECT_TEXT}'\nstdout:\n${out}\nstderr:\n${err}")
    endif()
  endif()
  if(DEFINED EXPECT_FILE AND NOT EXPECT_FILE STREQUAL "")
    if(NOT EXISTS "${EXPECT_FILE}")
      message(FATAL_ERROR "${EXPECT_FILE} was not written")
    endif()
    file(READ "${EXPECT_FILE}" content)
    string(REPLACE "|" ";" texts "${EXPECT_FILE_TEXT}")
    foreach(t IN LISTS texts)
      string(FIND "${content}" "${t}" pos)
      if(pos EQUAL -1)
        message(FATAL_ERROR "${EXPECT_FILE} lacks '${t}'")
      endif()
    endforeach()
  endif()
  return()
endif()

if(NOT ADASTAB_BUILD_TESTS OR NOT TARGET drill_string)
  return()
endif()

set(_ds_dir ${CMAKE_CURRENT_BINARY_DIR}/test_drill_string_out)
function(adastab_drill_string_test name rc text)
  list(JOIN ARGN "|" args)
  add_test(NAME ${name}
           COMMAND ${CMAKE_COMMAND} -DEXE=$<TARGET_FILE:drill_string> -DARGS=${args} -DEXPECT_RC=${rc}
                   -DEXPECT_TEXT=${text} ${_ds_file_args} -P ${CMAKE_CURRENT_FUNCTION_LIST_FILE})
  set_tests_properties(${name} PROPERTIES TIMEOUT 600 LABELS examples)
endfunction()

# The short run of every scenario x controller, with the JSON names scripts rely on.
set(_ds_file_args -DEXPECT_FILE=${_ds_dir}/quick.json
    "-DEXPECT_FILE_TEXT=drill_string|single_friction|noise_1|noise_200|switched_friction|two_frictions|ar_lqr_finite|ar_lqr_infinite|lqg|J_x|E_u|update_time_mean_us|update_time_max_us")
adastab_drill_string_test(example_drill_string_quick 0 "Adaptive (ar_lqr_finite) vs LQG"
                          --quick --no-progress --out ${_ds_dir}/quick --json ${_ds_dir}/quick.json)
set(_ds_file_args "")
adastab_drill_string_test(example_drill_string_quick_sweep 0 "Spectral sweep"
                          --quick --scenario none --sweep --controller ar_lqr_finite,lqg --out ${_ds_dir}/sweep
                          --json ${_ds_dir}/sweep.json)
adastab_drill_string_test(example_drill_string_help 0 "--sweep-points" --help)
adastab_drill_string_test(example_drill_string_parameter_sweep 0 "switched_friction with one printed datum changed"
                          --quick --scenario none --controller lqg --sweep-parameter switch_time
                          --sweep-values 0.5,2 --no-progress --out ${_ds_dir}/parameter_sweep
                          --json ${_ds_dir}/parameter_sweep.json)
adastab_drill_string_test(example_drill_string_bad_sweep_parameter 2 "unknown --sweep-parameter 'c_v3'"
                          --scenario none --sweep-parameter c_v3 --sweep-values 1 --out ${_ds_dir}/bad)
adastab_drill_string_test(example_drill_string_bad_sweep_value 2 "c_v2 must be finite and > 0"
                          --scenario none --sweep-parameter c_v2 --sweep-values 0.05,-1 --out ${_ds_dir}/bad)
adastab_drill_string_test(example_drill_string_sweep_values_alone 2 "--sweep-values needs --sweep-parameter"
                          --sweep-values 1 --out ${_ds_dir}/bad)
# --fault: a stuck actuator and missed deadlines on a short run; a bad token named, exit 2.
adastab_drill_string_test(example_drill_string_faults 0 "Adaptive (ar_lqr_finite) vs LQG"
                          --quick --scenario switched_friction --controller ar_lqr_finite,lqg --no-progress
                          --fault actuator:u1:stuck@1.2..1.5 --fault deadline:miss=0.05/2
                          --out ${_ds_dir}/faults --json ${_ds_dir}/faults.json)
adastab_drill_string_test(example_drill_string_bad_fault 2 "'q5'" --fault sensor:q5:nan@1 --out ${_ds_dir}/bad)
adastab_drill_string_test(example_drill_string_bad_scenario 2 "unknown scenario 'single_fiction'"
                          --scenario single_fiction --out ${_ds_dir}/bad)
adastab_drill_string_test(example_drill_string_bad_controller 2 "unknown controller 'lqr_finite'"
                          --controller lqr_finite --out ${_ds_dir}/bad)
adastab_drill_string_test(example_drill_string_bad_h 2 "--h must be finite and > 0" --h 0 --out ${_ds_dir}/bad)
adastab_drill_string_test(example_drill_string_bad_S 2 "--S must be >= n_max + 1" --S 3 --out ${_ds_dir}/bad)
adastab_drill_string_test(example_drill_string_bad_horizon 2 "--horizon (i_T) must be >= 1" --horizon -1
                          --out ${_ds_dir}/bad)
adastab_drill_string_test(example_drill_string_bad_duration 2 "--duration must be finite and >= 0"
                          --duration -2 --out ${_ds_dir}/bad)
adastab_drill_string_test(example_drill_string_bad_folder 2 "cannot be created"
                          --quick --out /proc/adastab_not_writable/x)
adastab_drill_string_test(example_drill_string_diverging 0 "stopped early"
                          --quick --scenario single_friction --controller lqg --divergence-threshold 5
                          --out ${_ds_dir}/diverging)

# Checks of the files the runs above wrote, after them (ctest fixtures).
find_program(ADASTAB_PYTHON3 NAMES python3)
if(ADASTAB_PYTHON3)
  set_tests_properties(example_drill_string_quick PROPERTIES FIXTURES_SETUP drill_string_quick_files)
  add_test(NAME example_drill_string_diagnostics
           COMMAND ${ADASTAB_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/examples/check_diagnostics.py
                   ${_ds_dir}/quick.json ${_ds_dir}/quick drill_string_)
  set_tests_properties(example_drill_string_diagnostics PROPERTIES
    TIMEOUT 120 LABELS examples FIXTURES_REQUIRED drill_string_quick_files)
  # Every name of the four summaries (scenarios, spectral sweep, parameter sweep, faults) documented.
  set_tests_properties(example_drill_string_quick_sweep PROPERTIES FIXTURES_SETUP drill_string_sweep_files)
  set_tests_properties(example_drill_string_parameter_sweep PROPERTIES FIXTURES_SETUP drill_string_sweep_files)
  set_tests_properties(example_drill_string_faults PROPERTIES FIXTURES_SETUP drill_string_sweep_files)
  add_test(NAME example_drill_string_json_documented
           COMMAND ${ADASTAB_PYTHON3} ${PROJECT_SOURCE_DIR}/tests/docs/check_output_format.py
                   ${PROJECT_SOURCE_DIR}/docs/output_format.md drill_string ${_ds_dir}/quick.json
                   ${_ds_dir}/sweep.json ${_ds_dir}/parameter_sweep.json ${_ds_dir}/faults.json)
  set_tests_properties(example_drill_string_json_documented PROPERTIES
    TIMEOUT 60 LABELS "examples;docs" FIXTURES_REQUIRED "drill_string_quick_files;drill_string_sweep_files")
endif()
