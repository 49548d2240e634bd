#!/usr/bin/env bash
# build.sh [BUILD_DIR] [extra cmake args...]: installs missing packages (and the console page's
# npm packages and chromium), configures and builds.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
shift || true
"$root/scripts/install-deps.sh"
"$root/scripts/install-web.sh"
# -g1 (line tables) is enough for backtraces and sanitizer reports and compiles ~30 % faster
# than -g; configure with -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O2 -g -DNDEBUG" for a debugger.
cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DHILSTATION_WERROR=ON \
  "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -g1 -DNDEBUG" "$@" >/dev/null
cmake --build "$build" -j"$(nproc)"
