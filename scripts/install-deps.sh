#!/usr/bin/env bash
# Installs the Debian 12 packages hilstation needs to build, test and run.
# Idempotent: prints nothing and exits 0 when everything is already present.
set -euo pipefail

packages=(
  build-essential cmake pkg-config ninja-build
  libeigen3-dev
  libboost-dev
  libopencv-dev libopencv-contrib-dev fonts-dejavu-core
  libserialport-dev
  libspdlog-dev libfmt-dev
  libgtest-dev libgmock-dev
  libtomlplusplus-dev libcli11-dev nlohmann-json3-dev
  libbenchmark-dev
  clang libclang-rt-14-dev
  # matlab/load_run.m under test: octave-cli prints figures headless through gnuplot's PNG
  # terminal (gnuplot-nox, no X server, no Ghostscript); Octave's default font is FreeSans.
  octave gnuplot-nox fonts-freefont-otf
  # The Slurm campaign engine under test: tests/support/slurm_cluster.sh runs a private one-node
  # cluster (munged, slurmctld, slurmd) from a scratch folder, nothing of /etc configured.
  slurm-wlm munge
  # The board firmware for the ATmega2560 (scripts/build-firmware.sh) and the simulated MCU that
  # runs it in the loop (simavr's library and headers)
  gcc-avr avr-libc libsimavr-dev
)

source "$(dirname "$0")/apt-packages.sh"
missing=()
for p in "${packages[@]}"; do
  if package_missing "$p"; then missing+=("$p"); fi
done
[ ${#missing[@]} -eq 0 ] && exit 0
install_packages install-deps "${missing[@]}"
