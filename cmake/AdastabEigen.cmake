# Find Eigen without passing a version to find_package: Eigen 5's version file
# rejects find_package(Eigen3 3.4) (its major version differs), so the minimum
# is checked here by hand. Used at build time and by the installed config.
if(NOT TARGET Eigen3::Eigen)
  if(COMMAND find_dependency)
    find_dependency(Eigen3 NO_MODULE)
  else()
    find_package(Eigen3 REQUIRED NO_MODULE)
  endif()
endif()
if(DEFINED Eigen3_VERSION AND Eigen3_VERSION VERSION_LESS 3.4)
  message(FATAL_ERROR "adastab needs Eigen >= 3.4 (found ${Eigen3_VERSION} at ${Eigen3_DIR})")
endif()
