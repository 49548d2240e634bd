# The browser tests of the live console (tests/browser/console_test.mjs), one per session kind.
#
# playwright-core from web/node_modules drives Debian's /usr/bin/chromium (scripts/install-web.sh
# installs both); screenshots land in the build tree's browser/. Serial: Chromium renders on both
# cores, and sessions beside it would miss their bands.
find_program(HILSTATION_NODE node)
if(NOT HILSTATION_NODE)
  message(WARNING "no node: the browser tests of the console are not registered")
  return()
endif()
foreach(kind rwa safe)
  if(kind STREQUAL "rwa")
    set(name Browser.RwaConsolePlotsLiveTakesAFaultAndStopsTheSession)
  else()
    set(name Browser.SafeConsoleShowsTheMovingPlatformAndStopsTheSession)
  endif()
  add_test(NAME ${name}
           COMMAND ${HILSTATION_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/console_test.mjs
                   --hilstation $<TARGET_FILE:hilstation> --source ${PROJECT_SOURCE_DIR}
                   --out ${PROJECT_BINARY_DIR}/browser --kind ${kind})
  set_tests_properties(${name} PROPERTIES LABELS e2e RUN_SERIAL TRUE TIMEOUT 180)
endforeach()
