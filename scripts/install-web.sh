#!/usr/bin/env bash
# Installs what the console page and its browser test need: web/node_modules from the committed
# lock file (npm ci) and Debian's chromium. Idempotent: prints nothing when everything is present.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)

# node and npm: Debian's (nodejs 18, npm), unless a node of its own is on the PATH already (a
# NodeSource nodejs carries npm and conflicts with Debian's npm package).
source "$root/scripts/apt-packages.sh"
missing=()
command -v node >/dev/null || missing+=(nodejs)
command -v npm >/dev/null || missing+=(npm)
if package_missing chromium; then missing+=(chromium); fi
if [ ${#missing[@]} -gt 0 ]; then install_packages install-web "${missing[@]}"; fi

# npm ci when node_modules is missing or older than the lock file (npm ci rewrites the folder,
# so its time stamp says when the lock file was last installed).
web="$root/web"
if [ ! -d "$web/node_modules" ] || [ "$web/package-lock.json" -nt "$web/node_modules" ]; then
  echo "install-web: npm ci in web/" >&2
  (cd "$web" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  touch "$web/node_modules"
fi
