include(GoogleTest)

# hilstation_tests(<folder> <label> <libraries...>): one GoogleTest executable per tested folder,
# built from tests/<folder>/*_test.cpp, every test carrying the tier label (unit, link or e2e).
function(hilstation_tests folder label)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*_test.cpp)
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
hilstation_tests(sim unit hilstation_sim)
hilstation_tests(controllers unit hilstation_controllers)
hilstation_tests(vision unit hilstation_vision)
hilstation_tests(drivers link hilstation_drivers)
hilstation_tests(daemon unit hilstation_daemon)
hilstation_tests(e2e e2e hilstation_daemon)

# The fuzz target carries its own ASan and UBSan (clang -fsanitize=fuzzer,address,undefined),
# so the sanitizer tree would only build and run the same binary a second time.
if(NOT HILSTATION_SANITIZE)
  add_subdirectory(fuzz)
endif()
