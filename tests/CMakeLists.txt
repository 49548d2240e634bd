include(GoogleTest)

# hilstation_tests(<folder> <label> <libraries...>): one GoogleTest executable per top-level source
# folder, built from tests/<folder>/**/*_test.cpp (the subfolders mirror the source tree), every
# test carrying the tier label (unit, link or e2e).
function(hilstation_tests folder label)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${folder}_tests ${sources})
  target_link_libraries(${folder}_tests PRIVATE ${ARGN} GTest::gtest GTest::gmock GTest::gtest_main
                        hilstation_warnings)
  target_include_directories(${folder}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${folder}_tests PRIVATE HILSTATION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Only the end-to-end tests run the executable; unit tests must not wait for it to build.
  if(label STREQUAL "e2e")
    target_compile_definitions(${folder}_tests PRIVATE HILSTATION_BINARY="$<TARGET_FILE:hilstation>")
    add_dependencies(${folder}_tests hilstation)
  endif()
  gtest_discover_tests(${folder}_tests PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

hilstation_tests(protocol unit hilstation_protocol)
hilstation_tests(timing unit hilstation_timing)
hilstation_tests(sim unit hilstation_sim_attitude hilstation_sim_safe hilstation_sim_orbit)
hilstation_tests(controllers unit hilstation_controllers_rwa hilstation_controllers_safe
                 hilstation_controllers_formation)
hilstation_tests(vision unit hilstation_vision)
hilstation_tests(drivers link hilstation_drivers)
hilstation_tests(daemon unit hilstation_daemon_cli)
hilstation_tests(e2e e2e hilstation_daemon_cli)

# Includes keep to the link graph: no lower library includes a higher one, no cycle.
add_test(NAME Layering.IncludesFollowTheLinkGraphWithoutCycles
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layering.sh ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/layers.txt)
set_tests_properties(Layering.IncludesFollowTheLinkGraphWithoutCycles PROPERTIES LABELS unit)

# The Debian package builds, holds the lab PC's files and runs from a scratch root. The plain
# tree only: the sanitizer tree's package would carry an instrumented binary.
if(NOT HILSTATION_SANITIZE)
  add_test(NAME Packaging.DebianPackageInstallsAndRunsFromAScratchRoot
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/packaging/package_test.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_VERSION})
  set_tests_properties(Packaging.DebianPackageInstallsAndRunsFromAScratchRoot PROPERTIES LABELS e2e)
endif()

# The fuzz target carries its own ASan and UBSan (clang -fsanitize=fuzzer,address,undefined),
# so the sanitizer tree would only build and run the same binary a second time.
if(NOT HILSTATION_SANITIZE)
  add_subdirectory(fuzz)
endif()
