# Board firmware in C11 (docs/firmware.md): the core, the HAL and the host port as host libraries
# for the emulator and the tests; the ATmega2560 ELFs through scripts/build-firmware.sh.

# The warning set of the issue's C rules, always fatal: the same sources must also build warning-
# free with avr-gcc (16-bit int), where the script uses these flags. -Wdouble-promotion catches a
# double sneaking into the float-only core.
add_library(hilstation_firmware_warnings INTERFACE)
target_compile_options(hilstation_firmware_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                       -Wconversion -Wdouble-promotion -Werror)

# hilstation_firmware_library(<folder> [deps...]): hilstation_library() for C folders, taking
# its place in the link graph that tests/layering checks.
function(hilstation_firmware_library folder)
  string(REPLACE "/" "_" name "hilstation_${folder}")
  set_property(GLOBAL APPEND PROPERTY HILSTATION_LIBRARIES ${name})
  set_property(GLOBAL PROPERTY HILSTATION_FOLDER_${name} ${folder})
  set_property(GLOBAL PROPERTY HILSTATION_LINKS_${name} ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/${folder}/*.c)
  if(sources)
    add_library(${name} STATIC ${sources})
    target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} PUBLIC ${ARGN} PRIVATE hilstation_firmware_warnings)
  else()
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(${name} INTERFACE ${ARGN})
  endif()
endfunction()

hilstation_firmware_library(firmware/hal)
hilstation_firmware_library(firmware/core hilstation_firmware_hal)
hilstation_firmware_library(firmware/ports/host hilstation_firmware_core)

# The ATmega2560 ELFs in build/firmware/avr, rebuilt when a firmware source changes (a few
# seconds of avr-gcc). Without gcc-avr the host libraries still build; the AVR build test fails.
find_program(HILSTATION_AVR_GCC avr-gcc)
if(HILSTATION_AVR_GCC)
  file(GLOB_RECURSE firmware_sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/firmware/*.c
       ${PROJECT_SOURCE_DIR}/firmware/*.h)
  set(HILSTATION_FIRMWARE_AVR_DIR ${PROJECT_BINARY_DIR}/firmware/avr PARENT_SCOPE)
  add_custom_command(
    OUTPUT ${PROJECT_BINARY_DIR}/firmware/avr/wheel_board.elf
           ${PROJECT_BINARY_DIR}/firmware/avr/valve_board.elf
    COMMAND ${PROJECT_SOURCE_DIR}/scripts/build-firmware.sh ${PROJECT_BINARY_DIR} > /dev/null
    DEPENDS ${firmware_sources} ${PROJECT_SOURCE_DIR}/scripts/build-firmware.sh
    COMMENT "Building the ATmega2560 firmware (wheel_board.elf, valve_board.elf)")
  add_custom_target(firmware_avr ALL DEPENDS ${PROJECT_BINARY_DIR}/firmware/avr/wheel_board.elf
                                             ${PROJECT_BINARY_DIR}/firmware/avr/valve_board.elf)
else()
  message(WARNING "avr-gcc not found: no ATmega2560 firmware and no simavr tests "
                  "(scripts/install-deps.sh installs gcc-avr avr-libc libsimavr-dev)")
endif()
