#!/usr/bin/env bash
# run_fuzz.sh FUZZER SEED_CORPUS SECONDS: fuzzes on a scratch copy of the seed corpus so the
# committed corpus never changes; exits non-zero (with the crash input kept) on any finding.
set -euo pipefail
fuzzer=$1 seeds=$2 seconds=$3
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cp -r "$seeds" "$work/corpus"
cd "$work"
"$fuzzer" -max_total_time="$seconds" -print_final_stats=1 -artifact_prefix="$work/" corpus 2>fuzz.log \
  || { tail -n 40 fuzz.log; mkdir -p /tmp/hilstation-fuzz-crashes; cp -f "$work"/crash-* "$work"/leak-* "$work"/timeout-* /tmp/hilstation-fuzz-crashes/ 2>/dev/null || true; echo "fuzz finding kept in /tmp/hilstation-fuzz-crashes"; exit 1; }
grep -E '^stat::(number_of_executed_units|peak_rss_mb)' fuzz.log || true
