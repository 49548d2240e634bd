# The libFuzzer targets (the board-link decoder, the console's command language) need clang (-fsanitize=fuzzer); the main build may use g++,
# so the target is compiled by clang++ directly from the protocol sources (std + Boost headers).
find_program(HILSTATION_CLANGXX NAMES clang++ clang++-14)
if(NOT HILSTATION_CLANGXX)
  message(STATUS "clang++ not found: the decoder fuzz target and its short test are skipped")
  return()
endif()

file(GLOB protocol_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/protocol/*.cpp)
set(fuzzer ${CMAKE_CURRENT_BINARY_DIR}/frame_decoder_fuzzer)
add_custom_command(
  OUTPUT ${fuzzer}
  COMMAND ${HILSTATION_CLANGXX} -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined
          -fno-sanitize-recover=all -I${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_SOURCE_DIR}/frame_decoder_fuzz.cpp ${protocol_sources} -o ${fuzzer}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/frame_decoder_fuzz.cpp ${protocol_sources}
  COMMENT "Building the decoder fuzz target with clang")
add_custom_target(fuzz_targets ALL DEPENDS ${fuzzer})

# A short run (20 s) on a scratch copy of the seed corpus is part of the suite; the long run
# is documented in docs/protocol.md.
add_test(NAME FrameDecoderFuzz.ShortRunFindsNothing
         COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
                 ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${fuzzer}
                 ${CMAKE_CURRENT_SOURCE_DIR}/corpus 20)
set_tests_properties(FrameDecoderFuzz.ShortRunFindsNothing PROPERTIES LABELS unit TIMEOUT 120)

# The console's command parser: its sources and the fault grammar it reads (std + nlohmann headers).
set(command_fuzzer ${CMAKE_CURRENT_BINARY_DIR}/command_parser_fuzzer)
set(command_sources ${PROJECT_SOURCE_DIR}/daemon/console/command_parser.cpp
                    ${PROJECT_SOURCE_DIR}/daemon/core/fault_spec.cpp)
add_custom_command(
  OUTPUT ${command_fuzzer}
  COMMAND ${HILSTATION_CLANGXX} -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined
          -fno-sanitize-recover=all -I${PROJECT_SOURCE_DIR}
          ${CMAKE_CURRENT_SOURCE_DIR}/command_parser_fuzz.cpp ${command_sources} -o ${command_fuzzer}
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/command_parser_fuzz.cpp ${command_sources}
          ${PROJECT_SOURCE_DIR}/daemon/console/command_parser.hpp
  COMMENT "Building the console command fuzz target with clang")
add_custom_target(command_fuzz_target ALL DEPENDS ${command_fuzzer})
add_test(NAME CommandParserFuzz.ShortRunFindsNothing
         COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
                 ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzz.sh ${command_fuzzer}
                 ${CMAKE_CURRENT_SOURCE_DIR}/command_corpus 20)
set_tests_properties(CommandParserFuzz.ShortRunFindsNothing PROPERTIES LABELS unit TIMEOUT 120)
