#!/usr/bin/env bash
# avr_build_test.sh SOURCE_DIR BUILD_DIR: scripts/build-firmware.sh builds both ATmega2560 ELFs,
# they fit the MCU with room for the stack, and they link neither a heap nor stdio.
set -euo pipefail
src=$1
build=$2
out=$build/firmware/avr
"$src/scripts/build-firmware.sh" "$build" >/dev/null
status=0
for board in wheel_board valve_board; do
  elf=$out/$board.elf
  # avr-size's Berkeley columns: text data bss.
  read -r text data bss _ < <(avr-size "$elf" | tail -1)
  flash=$((text + data))
  ram=$((data + bss))
  echo "$board: flash $flash of 262144 bytes, static RAM $ram of 8192 bytes"
  # Half the RAM for the static data at most: the other half is the stack's.
  if [ "$flash" -gt 262144 ] || [ "$ram" -gt 4096 ]; then
    echo "$board: too large" >&2
    status=1
  fi
  if avr-nm "$elf" | grep -Ew 'malloc|free|printf|vfprintf|puts'; then
    echo "$board: links a heap or stdio" >&2
    status=1
  fi
done
exit $status
