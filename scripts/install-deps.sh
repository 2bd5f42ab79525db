#!/bin/sh
# Installs the Debian packages gf needs (scripts/debian-packages.txt) that are
# not installed yet. As root it runs apt-get; otherwise it prints the exact
# command and fails, so that `make` stops with something to copy.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
missing=""
for p in $(grep -v '^[[:space:]]*#' "$here/debian-packages.txt" | tr -s ' \t' '\n' | grep -v '^$'); do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  case "$status" in
    *"install ok installed"*) ;;
    *) missing="$missing $p" ;;
  esac
done
[ -z "$missing" ] && exit 0
cmd="apt-get install -y --no-install-recommends$missing"
if [ "$(id -u)" != 0 ]; then
  echo "gf: missing Debian packages:$missing" >&2
  echo "gf: run as root:  apt-get update && DEBIAN_FRONTEND=noninteractive $cmd" >&2
  exit 1
fi
echo "gf: installing:$missing" >&2
apt-get update -qq
DEBIAN_FRONTEND=noninteractive $cmd
