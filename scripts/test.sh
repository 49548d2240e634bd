#!/usr/bin/env bash
# test.sh: installs what is missing, builds, and runs the whole suite with ctest.
#   --sanitize   build in build-asan with AddressSanitizer + UndefinedBehaviorSanitizer
# Extra arguments after the options go to ctest (e.g. -L unit, -R FrameDecoder).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$root/build
cmake_args=()
if [ "${1:-}" = "--sanitize" ]; then
  shift
  build=$root/build-asan
  # -O1 -g0 compiles the instrumented tree in less than half the time of -O2 -g
  # (rwa_session.cpp: 122 s -> 50 s); reports still name the functions. No NDEBUG here, so the
  # sanitizer run also checks every assert and Eigen's bounds.
  cmake_args=(-DHILSTATION_SANITIZE=ON -DHILSTATION_BENCH=OFF "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O1 -g0")
fi
"$root/scripts/build.sh" "$build" "${cmake_args[@]}"
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" "$@"
