# Session config, scheduler, sessions, telemetry, the emulator and the CLI.
hilstation_library(daemon hilstation_drivers hilstation_vision hilstation_controllers
                   tomlplusplus::tomlplusplus CLI11::CLI11 nlohmann_json::nlohmann_json
                   ${OpenCV_LIBS})
add_executable(hilstation main.cpp)
target_link_libraries(hilstation PRIVATE hilstation_daemon hilstation_warnings)
target_compile_definitions(hilstation_daemon PRIVATE HILSTATION_VERSION="${PROJECT_VERSION}")
