# The live console in headless Chromium (playwright-core from web/node_modules, Debian's
# /usr/bin/chromium; scripts/install-web.sh installs both): an RWA session watched, faulted and
# stopped from the page, a SAFE session's table view. Screenshots in the build tree's browser/.
# Serial: Chromium renders on both cores, and the sessions beside it would miss their bands.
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
