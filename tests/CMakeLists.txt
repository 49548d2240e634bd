include(GoogleTest)

# hilstation_tests(<folder> <label> <libraries...> [EXCLUDE <gtest filter>]): one GoogleTest
# executable per top-level source folder, built from tests/<folder>/**/*_test.cpp (the subfolders
# mirror the source tree), every test carrying the tier label (unit, link or e2e). EXCLUDE leaves
# the matching tests to a gtest_discover_tests of their own (tests that need a fixture).
function(hilstation_tests folder label)
  cmake_parse_arguments(PARSE_ARGV 2 arg "" "EXCLUDE" "")
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(${folder}_tests ${sources})
  target_link_libraries(${folder}_tests PRIVATE ${arg_UNPARSED_ARGUMENTS} GTest::gtest GTest::gmock
                        GTest::gtest_main hilstation_warnings)
  target_include_directories(${folder}_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${folder}_tests PRIVATE HILSTATION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # Only the end-to-end tests run the executable; unit tests must not wait for it to build.
  if(label STREQUAL "e2e")
    target_compile_definitions(${folder}_tests PRIVATE HILSTATION_BINARY="$<TARGET_FILE:hilstation>")
    add_dependencies(${folder}_tests hilstation)
  endif()
  set(filter)
  if(arg_EXCLUDE)
    set(filter TEST_FILTER "-${arg_EXCLUDE}")
  endif()
  gtest_discover_tests(${folder}_tests ${filter} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
endfunction()

hilstation_tests(protocol unit hilstation_protocol)
hilstation_tests(timing unit hilstation_timing)
hilstation_tests(sim unit hilstation_sim_attitude hilstation_sim_safe hilstation_sim_orbit)
hilstation_tests(controllers unit hilstation_controllers_rwa hilstation_controllers_safe
                 hilstation_controllers_formation)
hilstation_tests(vision unit hilstation_vision)
hilstation_tests(drivers link hilstation_drivers)
# protocol/, sim/safe and controllers/safe are the C++ side the C firmware is checked against.
hilstation_tests(firmware unit hilstation_firmware_ports_host hilstation_protocol hilstation_sim_safe
                 hilstation_controllers_safe)
# The bench that runs a C board on the host port with protocol/ as the host side.
target_sources(firmware_tests PRIVATE firmware/firmware_test_support.cpp)
hilstation_tests(daemon unit hilstation_daemon_cli)
# The tests that judge real-time control bands (settling, tail, chatter, the offset estimate) and
# the console's heavy load tests hold one lock: two band sessions side by side on the 2-core CI
# machine missed their bands (chatter 0.043 against 0.04 and an offset peak of 0.151 V against
# 0.1 +- 0.03 V for 4.68 while 4.69 ran beside it); the other tests still run beside them.
set(realtime_band_tests "FirmwareInTheLoop.SessionSettlesInsideHalfADegreeWithin20sAndHoldsTheTail:Configurations/FaultFreeSession.*:Scenarios/ThesisFaultSession.*:ImpairedLink.RidesThroughLossCorruptionAndAShortOutage:SafeSession.FullyActuatedAndUnderactuatedAcquireTheTargetAndFullyActuatedSettlesFirst:Console.TwentyReadingClientsAndAStalledOneLoseTheSessionNothing:Console.AClientThatNeverReadsLosesItsOldestMessagesAndTheSessionRunsOn")
hilstation_tests(e2e e2e hilstation_daemon_cli
                 EXCLUDE "CampaignOnSlurm.*:Campaign.*:CampaignReport.*:${realtime_band_tests}")
gtest_discover_tests(e2e_tests TEST_FILTER "${realtime_band_tests}" DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS e2e RESOURCE_LOCK realtime_bands)
# The firmware-in-the-loop tests run the ATmega2560 wheel firmware as the emulator's board.
if(TARGET firmware_avr)
  target_compile_definitions(e2e_tests PRIVATE HILSTATION_FIRMWARE_AVR_DIR="${HILSTATION_FIRMWARE_AVR_DIR}")
  add_dependencies(e2e_tests firmware_avr)
endif()

# A campaign keeps every core busy (its pool, or the Slurm tasks): alone, so that it never shares
# the machine with the real-time HIL sessions, whose control bands it would disturb (an offset
# estimate of 81 mV against 50 mV, a chatter index of 0.042 against 0.04, in a CI run where the
# 3,000-case results campaign ran beside them).
gtest_discover_tests(e2e_tests TEST_FILTER "Campaign.*:CampaignReport.*" DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS e2e RUN_SERIAL TRUE)

# The Slurm engine against a real Slurm: a private one-node cluster (munged, slurmctld, slurmd)
# started before and stopped after the tests that submit to it, its files in a folder of its
# own per build tree (short: the munge socket's path must fit a sockaddr_un). As root only
# (slurmd starts the job steps): elsewhere the start is skipped, and the tests skip with it.
string(MD5 build_hash "${PROJECT_BINARY_DIR}")
string(SUBSTRING "${build_hash}" 0 8 build_hash)
set(slurm_cluster /tmp/hilstation-slurm-${build_hash})
add_test(NAME SlurmCluster.Start
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/slurm_cluster.sh start ${slurm_cluster})
add_test(NAME SlurmCluster.Stop
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/support/slurm_cluster.sh stop ${slurm_cluster})
set_tests_properties(SlurmCluster.Start PROPERTIES FIXTURES_SETUP slurm_cluster SKIP_RETURN_CODE 77)
set_tests_properties(SlurmCluster.Stop PROPERTIES FIXTURES_CLEANUP slurm_cluster)
set_tests_properties(SlurmCluster.Start SlurmCluster.Stop PROPERTIES LABELS e2e
                     RESOURCE_LOCK slurm_cluster)
gtest_discover_tests(e2e_tests TEST_FILTER "CampaignOnSlurm.*" DISCOVERY_TIMEOUT 60
                     PROPERTIES LABELS e2e FIXTURES_REQUIRED slurm_cluster RESOURCE_LOCK slurm_cluster
                                ENVIRONMENT "HILSTATION_SLURM_CLUSTER=${slurm_cluster}"
                                RUN_SERIAL TRUE)

# Includes keep to the link graph: no lower library includes a higher one, no cycle.
add_test(NAME Layering.IncludesFollowTheLinkGraphWithoutCycles
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/layering/check_layering.sh ${PROJECT_SOURCE_DIR}
                 ${PROJECT_BINARY_DIR}/layers.txt)
set_tests_properties(Layering.IncludesFollowTheLinkGraphWithoutCycles PROPERTIES LABELS unit)

# The ATmega2560 ELFs in simavr (daemon/emulator's SimulatedAvr), and the firmware-in-the-loop
# wheel board on them.
if(TARGET firmware_avr)
  hilstation_tests(firmware_sim link hilstation_daemon_emulator hilstation_protocol)
  target_compile_definitions(firmware_sim_tests
                             PRIVATE HILSTATION_FIRMWARE_AVR_DIR="${HILSTATION_FIRMWARE_AVR_DIR}")
  add_dependencies(firmware_sim_tests firmware_avr)
else()
  message(WARNING "no avr-gcc: the simavr firmware tests are not built")
endif()

# The ATmega2560 firmware builds with avr-gcc (scripts/build-firmware.sh) and fits. The plain tree
# only: the AVR build takes no sanitizer, so a second run would check the same ELFs.
if(NOT HILSTATION_SANITIZE)
  add_test(NAME Firmware.AvrBuildFitsTheAtmega2560WithoutHeapOrStdio
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/firmware/avr_build_test.sh ${PROJECT_SOURCE_DIR}
                   ${PROJECT_BINARY_DIR})
  set_tests_properties(Firmware.AvrBuildFitsTheAtmega2560WithoutHeapOrStdio PROPERTIES LABELS unit)
endif()

# The Debian package builds, holds the lab PC's files and runs from a scratch root. The plain
# tree only: the sanitizer tree's package would carry an instrumented binary.
if(NOT HILSTATION_SANITIZE)
  add_test(NAME Packaging.DebianPackageInstallsAndRunsFromAScratchRoot
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/packaging/package_test.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_VERSION})
  set_tests_properties(Packaging.DebianPackageInstallsAndRunsFromAScratchRoot PROPERTIES LABELS e2e)
endif()

# The console page in Chromium. The plain tree only: the page and the browser are the same in the
# sanitizer tree, and its slower daemon would only stretch the waits.
if(NOT HILSTATION_SANITIZE)
  add_subdirectory(browser)
endif()

# The fuzz target carries its own ASan and UBSan (clang -fsanitize=fuzzer,address,undefined),
# so the sanitizer tree would only build and run the same binary a second time.
if(NOT HILSTATION_SANITIZE)
  add_subdirectory(fuzz)
endif()
