#!/usr/bin/env bash
# package.sh: installs what is missing, builds, and makes the Debian package
# build/hilstation_<version>_amd64.deb (packaging/CMakeLists.txt). Install it on a lab PC with
#   sudo apt-get install ./build/hilstation_<version>_amd64.deb
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/build.sh" "$root/build"
cd "$root/build"
cpack -G DEB >/dev/null
ls "$root"/build/hilstation_*_*.deb
