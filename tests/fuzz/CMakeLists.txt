# The libFuzzer targets need clang (-fsanitize=fuzzer); the main build may use g++, so each
# target is compiled by clang++ directly from the sources it fuzzes (std and header-only
# libraries: Boost, nlohmann-json).
find_program(HILSTATION_CLANGXX NAMES clang++ clang++-14)
if(NOT HILSTATION_CLANGXX)
  message(STATUS "clang++ not found: the fuzz targets and their short runs are skipped")
  return()
endif()

# hilstation_fuzz_target(<test suite> <target source> <corpus folder> SOURCES <...> [HEADERS <...>]):
# the fuzzer binary, and a short run (20 s) on a scratch copy of the seed corpus in the suite;
# the long runs are documented in docs/protocol.md and docs/console.md.
function(hilstation_fuzz_target suite target_source corpus)
  cmake_parse_arguments(PARSE_ARGV 3 arg "" "" "SOURCES;HEADERS")
  get_filename_component(name ${target_source} NAME_WE)
  set(fuzzer ${CMAKE_CURRENT_BINARY_DIR}/${name}er)
  add_custom_command(
    OUTPUT ${fuzzer}
    COMMAND ${HILSTATION_CLANGXX} -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined
            -fno-sanitize-recover=all -I${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_SOURCE_DIR}/${target_source} ${arg_SOURCES} -o ${fuzzer}
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${target_source} ${arg_SOURCES} ${arg_HEADERS}
    COMMENT "Building the fuzz target ${name} with clang")
  add_custom_target(${name}_target ALL DEPENDS ${fuzzer})
  add_test(NAME ${suite}.ShortRunFindsNothing
           COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
                   ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${fuzzer}
                   ${CMAKE_CURRENT_SOURCE_DIR}/${corpus} 20)
  set_tests_properties(${suite}.ShortRunFindsNothing PROPERTIES LABELS unit TIMEOUT 120)
endfunction()

file(GLOB protocol_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/protocol/*.cpp)
hilstation_fuzz_target(FrameDecoderFuzz frame_decoder_fuzz.cpp corpus SOURCES ${protocol_sources})
# The console's command language and the fault grammar it reads.
hilstation_fuzz_target(CommandParserFuzz command_parser_fuzz.cpp command_corpus
                       SOURCES ${PROJECT_SOURCE_DIR}/daemon/console/command_parser.cpp
                               ${PROJECT_SOURCE_DIR}/daemon/core/fault_spec.cpp
                       HEADERS ${PROJECT_SOURCE_DIR}/daemon/console/command_parser.hpp
                               ${PROJECT_SOURCE_DIR}/daemon/session/live_session.hpp)
