#!/usr/bin/env bash
# run.sh [CONFIG] [hilstation run options...]: installs what is missing, builds, and runs an RWA
# HIL session against the wheel-board emulator (the embedded default):
#   hilstation run config/rwa_orthogonal3.toml --emulate
# The run directory (telemetry.csv, events.log, summary.json, attitude.png, wheels.png) is
# printed at the end.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/build.sh" "$root/build" >&2
config=${1:-$root/config/rwa_orthogonal3.toml}
shift || true
cd "$root"
exec "$root/build/daemon/hilstation" run "$config" --emulate "$@"
