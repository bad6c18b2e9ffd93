# ctest docs.self_contained: the repository stands on its own. No file may
# send a reader to the development workspace's notes (the thesis errata file,
# the founding design brief, the shared folder): what the project adopted
# from them is written in its own docs, docs/interpretations.md above all. Run as
#   cmake -DSOURCE_DIR=<repo> -P tests/docs/check_self_contained.cmake
# The patterns are assembled from pieces so that this file does not match them.
cmake_minimum_required(VERSION 3.25)
if(NOT SOURCE_DIR)
  message(FATAL_ERROR "check_self_contained: pass -DSOURCE_DIR=<repository root>")
endif()
file(GLOB_RECURSE files LIST_DIRECTORIES false RELATIVE ${SOURCE_DIR}
     ${SOURCE_DIR}/include/* ${SOURCE_DIR}/src/* ${SOURCE_DIR}/examples/* ${SOURCE_DIR}/scripts/*
     ${SOURCE_DIR}/tests/* ${SOURCE_DIR}/bench/* ${SOURCE_DIR}/docs/*.md ${SOURCE_DIR}/data/*.md
     ${SOURCE_DIR}/cmake/* ${SOURCE_DIR}/README.md ${SOURCE_DIR}/CMakeLists.txt)
string(CONCAT errata "thesis-" "notes")
string(CONCAT brief "DESIGN" "[.]md")
string(CONCAT shared "[.][.]/" "shared")
set(found 0)
foreach(f IN LISTS files)
  if(f MATCHES "[.](csv|png|pdf|svg|json)$")
    continue()
  endif()
  foreach(p IN ITEMS "${errata}" "${brief}" "${shared}")
    file(STRINGS ${SOURCE_DIR}/${f} hits REGEX "${p}")
    foreach(line IN LISTS hits)
      message(SEND_ERROR "${f}: refers to the workspace notes: ${line}")
      set(found 1)
    endforeach()
  endforeach()
endforeach()
list(LENGTH files count)
if(found)
  message(FATAL_ERROR "check_self_contained: references outside the repository (see above)")
endif()
message(STATUS "check_self_contained: ${count} files, no reference outside the repository")
