#!/usr/bin/env bash
# rwa_control_quality.sh [run|simulate] [hilstation options...]: the RWA control-quality matrix of
# docs/performance.md ("Control quality"): the three layouts fault-free (25 s) and Eqs. 4.68 / 4.69
# (40 s), lab profile, one session at a time, against the emulator (`run --emulate`, default) or
# in process (`simulate`). Prints one Markdown row per session: settling, largest angle over the
# last 10 s and from 20 s on, chatter index, torque RMS above 1 Hz over the slew, wheel 1's
# offset-estimate peak. Extra options go to every session; CONFIGS=DIR takes rwa_<layout>.toml
# from DIR instead of config/ (a variant under study). Reports numbers; never passes or fails.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
mode=${1:-run}
shift || true
hilstation=${HILSTATION:-$root/build/daemon/hilstation}
configs=${CONFIGS:-$root/config}
out=$(mktemp -d /tmp/rwa-control-quality.XXXXXX)
trap 'rm -rf "$out"' EXIT

# The value of a scalar key in summary.json (one key per line, as the daemon writes it).
summary_value() { awk -v k="\"$2\":" '$1 == k { sub(/,$/, "", $2); print $2; exit }' "$1/summary.json"; }

# The first element of an array key in summary.json.
summary_first() {
  awk -v k="\"$2\":" '$1 == k { getline; sub(/,$/, "", $1); print $1; exit }' "$1/summary.json"
}

# The largest |Euler angle| in degrees at t >= 20 s, from telemetry.csv.
max_from_20s() {
  awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) col[$i] = i; next }
           $col["t_s"] >= 20 { for (a = 0; a < 3; ++a) { v = $col["euler_" substr("xyz", a + 1, 1) "_deg"];
                                                          if (v < 0) v = -v; if (v > m) m = v } }
           END { printf "%.3f", m }' "$1/telemetry.csv"
}

printf '| %s | session | settling | tail max | max from 20 s | chatter index | torque RMS > 1 Hz | wheel 1 offset peak |\n' "$mode"
printf '|---|---|---|---|---|---|---|---|\n'
for case in "orthogonal3 25 -" "standard4 25 -" "pyramid4 25 -" "orthogonal3 40 4.68" \
            "standard4 40 4.69"; do
  read -r layout duration scenario <<<"$case"
  dir=$out/$layout-$scenario
  args=("$mode" "$configs/rwa_$layout.toml" --duration "$duration" --out "$dir" --quiet)
  [[ $mode == run ]] && args+=(--emulate)
  [[ $scenario != - ]] && args+=(--scenario "$scenario")
  "$hilstation" "${args[@]}" "$@" >"$dir.log" 2>&1 || { cat "$dir.log" >&2; exit 1; }
  name=$layout
  [[ $scenario != - ]] && name="$layout, Eq. $scenario"
  settling=$(summary_value "$dir" settling_time_s)
  [[ $settling == null ]] && settling=never || settling=$(printf '%.2f s' "$settling")
  printf '| %s | %s | %s | %.3f° | %s° | %.3f | %.1e N m | %.3f V |\n' "$mode" "$name" \
    "$settling" "$(summary_value "$dir" max_abs_euler_deg_tail)" \
    "$(max_from_20s "$dir")" "$(summary_value "$dir" chatter_index)" \
    "$(summary_value "$dir" chatter_torque_rms_Nm)" \
    "$(summary_first "$dir" offset_estimate_V_max_abs)"
done
