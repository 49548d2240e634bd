#!/usr/bin/env bash
# Installs what the console page and its browser test need: web/node_modules from the committed
# lock file (npm ci) and Debian's chromium. Idempotent: prints nothing when everything is present.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)

# node and npm: Debian's (nodejs 18, npm), unless a node of its own is on the PATH already (a
# NodeSource nodejs carries npm and conflicts with Debian's npm package).
missing=()
command -v node >/dev/null || missing+=(nodejs)
command -v npm >/dev/null || missing+=(npm)
if ! dpkg-query -W -f='${Status}' chromium 2>/dev/null | grep -q '^install ok installed$'; then
  missing+=(chromium)
fi
if [ ${#missing[@]} -gt 0 ]; then
  if [ "$(id -u)" -ne 0 ]; then
    echo "install-web: missing packages: ${missing[*]}" >&2
    echo "install-web: run as root (or: sudo $0)" >&2
    exit 1
  fi
  echo "install-web: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

# npm ci when node_modules is missing or older than the lock file (npm ci rewrites the folder,
# so its time stamp says when the lock file was last installed).
web="$root/web"
if [ ! -d "$web/node_modules" ] || [ "$web/package-lock.json" -nt "$web/node_modules" ]; then
  echo "install-web: npm ci in web/" >&2
  (cd "$web" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  touch "$web/node_modules"
fi
