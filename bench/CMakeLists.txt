# Timing and throughput measurements; they report numbers and never pass or fail.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(source ${bench_sources})
  get_filename_component(name ${source} NAME_WE)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE hilstation_daemon_cli benchmark::benchmark hilstation_warnings)
  target_compile_definitions(${name} PRIVATE HILSTATION_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
