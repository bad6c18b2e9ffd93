# Install this build into a staging prefix, then configure, build and run an
# outside consumer project against it with find_package(adastab CONFIG).
# Tests ordered by fixtures, so a failure says which step broke.
set(stage ${CMAKE_CURRENT_BINARY_DIR}/stage)
set(consumer_build ${CMAKE_CURRENT_BINARY_DIR}/consumer-build)

add_test(NAME package.install
  COMMAND ${CMAKE_COMMAND} -E env --unset=DESTDIR
          ${CMAKE_COMMAND} --install ${PROJECT_BINARY_DIR} --prefix ${stage})
set_tests_properties(package.install PROPERTIES FIXTURES_SETUP adastab_installed)

# The installed files must not point back into the build or source tree.
add_test(NAME package.no_build_paths
  COMMAND ${CMAKE_COMMAND} -DSTAGE=${stage} -DFORBIDDEN=${PROJECT_BINARY_DIR}
          -DFORBIDDEN2=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_no_build_paths.cmake)
set_tests_properties(package.no_build_paths PROPERTIES FIXTURES_REQUIRED adastab_installed)

add_test(NAME package.consumer_configure
  COMMAND ${CMAKE_COMMAND} -S ${CMAKE_CURRENT_SOURCE_DIR}/consumer -B ${consumer_build}
          -DCMAKE_PREFIX_PATH=${stage} -DCMAKE_BUILD_TYPE=Release
          -DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER} --fresh)
set_tests_properties(package.consumer_configure PROPERTIES
  FIXTURES_REQUIRED adastab_installed FIXTURES_SETUP consumer_configured)

add_test(NAME package.consumer_build COMMAND ${CMAKE_COMMAND} --build ${consumer_build})
set_tests_properties(package.consumer_build PROPERTIES
  FIXTURES_REQUIRED consumer_configured FIXTURES_SETUP consumer_built)

# One consumer per component (consumer/CMakeLists.txt), each run here.
foreach(c IN ITEMS core hinf sparse optimize simulation)
  add_test(NAME package.consumer_${c}_run COMMAND ${consumer_build}/consumer_${c})
  set_tests_properties(package.consumer_${c}_run PROPERTIES
    FIXTURES_REQUIRED consumer_built PASS_REGULAR_EXPRESSION "consumer_${c}: ok")
endforeach()
add_test(NAME package.consumer_run COMMAND ${consumer_build}/consumer)
set_tests_properties(package.consumer_run PROPERTIES
  FIXTURES_REQUIRED consumer_built PASS_REGULAR_EXPRESSION "consumer: ok")
