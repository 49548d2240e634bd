#!/usr/bin/env bash
# build-firmware.sh [BUILD_DIR]: builds the board firmware for the ATmega2560 with Debian's
# gcc-avr/avr-libc into BUILD_DIR/firmware/avr (default build/): wheel_board.elf and
# valve_board.elf, an Intel hex of each for avrdude, and their avr-size figures on stdout.
# FIRMWARE_BAUD (default 57600) sets USART0's rate. The whole build is a few seconds, so it is
# not incremental.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
out=$build/firmware/avr
baud=${FIRMWARE_BAUD:-57600}
for tool in avr-gcc avr-objcopy avr-size; do
  command -v "$tool" >/dev/null || {
    echo "build-firmware: $tool not found (scripts/install-deps.sh installs gcc-avr avr-libc)" >&2
    exit 1
  }
done
mkdir -p "$out"
# The warnings are firmware/CMakeLists.txt's, here with a 16-bit int and a 32-bit double.
flags=(-mmcu=atmega2560 -DF_CPU=16000000UL "-DFW_AVR_BAUD=${baud}UL" -std=c11 -Os -g
       -ffunction-sections -fdata-sections -Wl,--gc-sections
       -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wdouble-promotion -Werror -I"$root")
core=("$root"/firmware/core/*.c "$root"/firmware/ports/avr/avr_port.c)
for board in wheel_board valve_board; do
  avr-gcc "${flags[@]}" "${core[@]}" "$root/firmware/ports/avr/${board}_main.c" -o "$out/$board.elf"
  avr-objcopy -O ihex -R .eeprom "$out/$board.elf" "$out/$board.hex"
done
avr-size --format=avr --mcu=atmega2560 "$out/wheel_board.elf" "$out/valve_board.elf"
