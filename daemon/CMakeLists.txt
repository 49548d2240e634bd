# The daemon by job, each folder a library (docs/architecture.md):
#   core -> telemetry, results, emulator -> config -> session -> session/<testbed> -> cli;
#   session -> console -> cli;
#   config, results -> campaign -> cli.
hilstation_library(daemon/core hilstation_drivers hilstation_timing)
hilstation_library(daemon/telemetry hilstation_daemon_core)
hilstation_library(daemon/results hilstation_daemon_core nlohmann_json::nlohmann_json
                   ${OpenCV_LIBS})
hilstation_library(daemon/emulator hilstation_daemon_core hilstation_sim_attitude
                   hilstation_sim_safe hilstation_controllers_safe hilstation_vision)
# The firmware-in-the-loop wheel board runs the AVR firmware in simavr (Debian libsimavr-dev,
# scripts/install-deps.sh); simavr's headers include each other without their folder.
find_library(HILSTATION_SIMAVR simavr REQUIRED)
find_path(HILSTATION_SIMAVR_INCLUDE simavr/sim_avr.h REQUIRED)
target_include_directories(hilstation_daemon_emulator SYSTEM PRIVATE ${HILSTATION_SIMAVR_INCLUDE}
                           ${HILSTATION_SIMAVR_INCLUDE}/simavr)
target_link_libraries(hilstation_daemon_emulator PUBLIC ${HILSTATION_SIMAVR})
hilstation_library(daemon/config hilstation_daemon_emulator hilstation_controllers_rwa
                   hilstation_controllers_formation hilstation_vision tomlplusplus::tomlplusplus)
hilstation_library(daemon/session hilstation_daemon_config hilstation_daemon_telemetry
                   hilstation_daemon_results hilstation_daemon_emulator)
hilstation_library(daemon/session/rwa hilstation_daemon_session)
hilstation_library(daemon/session/safe hilstation_daemon_session)
hilstation_library(daemon/session/formation hilstation_daemon_session)
hilstation_library(daemon/console hilstation_daemon_session)
hilstation_library(daemon/campaign hilstation_daemon_config hilstation_daemon_results)
hilstation_library(daemon/cli hilstation_daemon_session_rwa hilstation_daemon_session_safe
                   hilstation_daemon_session_formation hilstation_daemon_console
                   hilstation_daemon_campaign CLI11::CLI11)
target_compile_definitions(hilstation_daemon_cli PRIVATE HILSTATION_VERSION="${PROJECT_VERSION}"
                           HILSTATION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(hilstation cli/main.cpp)
target_link_libraries(hilstation PRIVATE hilstation_daemon_cli hilstation_warnings)
include(GNUInstallDirs)
install(TARGETS hilstation RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
