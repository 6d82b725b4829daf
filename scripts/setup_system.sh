#!/usr/bin/env bash
# Installs the Debian packages tog needs, only those that are missing.
#   bash scripts/setup_system.sh         everything (what `make setup` runs)
#   bash scripts/setup_system.sh core    only what the core install (kg, cli, service) needs
# core:
#   wordnet-base, wordnet-sense-index : WordNet 3.0 database for nltk (offline; `kg add-class`, generators)
# grasp extra (open3d, torch):
#   libusb-1.0-0                      : needed by `import open3d`
#   libvulkan1, mesa-vulkan-drivers   : open3d offscreen rendering on the CPU
#   libgomp1                          : OpenMP runtime used by open3d / torch
set -u
core_pkgs="wordnet-base wordnet-sense-index"
grasp_pkgs="libusb-1.0-0 libvulkan1 mesa-vulkan-drivers libgomp1"
case "${1:-all}" in
  core) pkgs="$core_pkgs" ;;
  all) pkgs="$core_pkgs $grasp_pkgs" ;;
  *) echo "usage: $0 [core|all]" >&2; exit 2 ;;
esac
if ! command -v dpkg-query >/dev/null 2>&1; then
  echo "setup: not a Debian/Ubuntu system; install the equivalents of: $pkgs" >&2
  exit 0
fi
missing=""
for p in $pkgs; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing="$missing $p"
done
[ -z "$missing" ] && exit 0
if [ "$(id -u)" = 0 ]; then sudo=""
elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then sudo="sudo"
else
  echo "setup: missing Debian packages:$missing" >&2
  echo "setup: run: sudo apt-get update && sudo apt-get install -y --no-install-recommends$missing" >&2
  exit 1
fi
echo "setup: installing Debian packages:$missing"
# wait for another apt/dpkg run (a second `make setup`, unattended upgrades) instead of failing on its lock
lock="-o DPkg::Lock::Timeout=600"
$sudo apt-get $lock update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get $lock install -y -qq --no-install-recommends $missing
