# Sourced by the install scripts: the Debian packages they need, installed through apt-get.
#   package_missing PKG            true when PKG is not installed
#   install_packages WHO PKG...    installs them (as root; otherwise says what is missing and
#                                  exits 1), WHO naming the script in its messages

package_missing() {
  ! dpkg-query -W -f='${Status}' "$1" 2>/dev/null | grep -q '^install ok installed$'
}

install_packages() {
  local who=$1
  shift
  if [ "$(id -u)" -ne 0 ]; then
    echo "$who: missing packages: $*" >&2
    echo "$who: run as root (or: sudo $0)" >&2
    exit 1
  fi
  echo "$who: installing $*" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq --no-install-recommends "$@" >/dev/null
}
