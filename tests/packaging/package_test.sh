#!/usr/bin/env bash
# package_test.sh BUILD_DIR VERSION: the Debian package of BUILD_DIR builds, holds what a lab PC
# needs, and its binary runs from a scratch root (dpkg -x) on an installed session file found by
# its name.
set -euo pipefail
build=$1
version=$2
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
fail() { echo "package_test: $*" >&2; exit 1; }

cpack -G DEB --config "$build/CPackConfig.cmake" -B "$scratch/cpack" >"$scratch/cpack.log" 2>&1 ||
  { cat "$scratch/cpack.log" >&2; fail "cpack failed"; }
deb=$scratch/cpack/hilstation_${version}_amd64.deb
[ -f "$deb" ] || fail "no $deb (cpack wrote: $(ls "$scratch/cpack"))"

contents=$(dpkg-deb --contents "$deb")
for file in ./usr/bin/hilstation ./usr/share/hilstation/config/rwa_orthogonal3.toml \
            ./usr/share/hilstation/config/safe_full.toml ./usr/lib/systemd/system/hilstation@.service \
            ./etc/security/limits.d/hilstation.conf ./usr/share/hilstation/udev/99-hilstation-radio.rules \
            ./usr/share/doc/hilstation/operator-guide.md ./usr/share/hilstation/matlab/load_run.m \
            ./usr/share/hilstation/web/index.html ./usr/share/hilstation/web/src/main.js \
            ./usr/share/hilstation/web/node_modules/openmct/dist/openmct.js \
            ./usr/share/hilstation/web/node_modules/three/build/three.module.js; do
  grep -q " $file\$" <<<"$contents" || fail "the package lacks $file"
done
depends=$(dpkg-deb --field "$deb" Depends)
for dependency in adduser libopencv-core libserialport0 libtomlplusplus libspdlog; do
  grep -q "$dependency" <<<"$depends" || fail "Depends lacks $dependency: $depends"
done
grep -q '^/etc/security/limits.d/hilstation.conf$' < <(dpkg-deb --ctrl-tarfile "$deb" | tar -xO ./conffiles) ||
  fail "the limits file is not a conffile"

root=$scratch/root
dpkg -x "$deb" "$root"
grep -q "^@hilstation  -  rtprio   95$" "$root/etc/security/limits.d/hilstation.conf" || fail "limits: no rtprio"
exec_start=$(sed -n 's/^ExecStart=\([^ ]*\) .*/\1/p' "$root/usr/lib/systemd/system/hilstation@.service")
[ -x "$root$exec_start" ] || fail "the unit starts $exec_start, which the package does not install"
"$root/usr/bin/hilstation" version | grep -q "^hilstation $version\$" || fail "version does not say $version"
# The installed binary serves the installed page.
"$root/usr/bin/hilstation" doctor --json | tr -d ' \n' | grep -q '"id":"console","status":"ok"' ||
  fail "doctor of the installed binary does not find the console page under share/hilstation/web"
(cd "$scratch" && "$root/usr/bin/hilstation" simulate rwa_orthogonal3 --duration 3 --quiet --out run) \
  >"$scratch/simulate.log" 2>&1 || { cat "$scratch/simulate.log" >&2; fail "simulate of the installed rwa_orthogonal3 failed"; }
for file in summary.json effective-config.toml telemetry.csv attitude.png; do
  [ -s "$scratch/run/$file" ] || fail "the installed binary's run has no $file"
done
grep -q "/usr/share/hilstation/config/rwa_orthogonal3.toml" "$scratch/simulate.log" ||
  grep -q '"rwa_orthogonal3"' "$scratch/run/summary.json" || fail "the run is not of the installed file"
echo "package_test: $(basename "$deb") ($(stat -c %s "$deb") bytes) installs and runs"
