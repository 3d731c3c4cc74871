#!/usr/bin/env bash
# Installs what tuvcast needs on a fresh Debian machine with no GPU:
#  - Mesa lavapipe (Vulkan on the CPU), from bookworm-backports on Debian 12, where no Vulkan
#    driver is present. Debian 12's stock Mesa 22.3 works too (tuvcast chunks its loops for it),
#    but it is ~1.8x slower, so backports is preferred.
#  - the Vulkan loader (libvulkan1), which wgpu opens at run time;
#  - with --test-models, Debian's assimp-testmodels (real glTF inputs for the tests).
# It is idempotent: a second run installs nothing. It never writes a host name: the backports
# entry reuses the URIs of the machine's own Debian entry.
set -euo pipefail

want_models=0
for a in "$@"; do
  case "$a" in
    --test-models) want_models=1 ;;
    *) echo "usage: $0 [--test-models]" >&2; exit 2 ;;
  esac
done

cd "$(dirname "$0")/.."
. scripts/lib/prereq.sh

have_vulkan_driver() {
  ldconfig -p 2>/dev/null | grep -q 'libvulkan\.so\.1' || return 1
  ls /usr/share/vulkan/icd.d/*.json /etc/vulkan/icd.d/*.json >/dev/null 2>&1 || return 1
}

# Prints the URIs of the machine's own Debian main archive entry (not -security), from either a
# deb822 .sources file or a one-line sources.list.
debian_uris() {
  local f
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    awk '
      BEGIN { RS=""; FS="\n" }
      {
        uris=""; suites=""
        for (i = 1; i <= NF; i++) {
          if ($i ~ /^URIs:/)   { sub(/^URIs:[ \t]*/, "", $i); uris=$i }
          if ($i ~ /^Suites:/) { sub(/^Suites:[ \t]*/, "", $i); suites=$i }
        }
        if (suites ~ /(^| )bookworm( |$)/ && uris != "") print uris
      }' "$f"
  done
  if [ -f /etc/apt/sources.list ]; then
    awk '$1 == "deb" && $3 == "bookworm" { print $2 }' /etc/apt/sources.list
  fi
}

backports_entry() {
  local list=/etc/apt/sources.list.d/tuvcast-bookworm-backports.sources
  [ -f "$list" ] && return 0
  local uris
  uris=$(debian_uris | head -n 1)
  if [ -z "$uris" ]; then
    echo "setup-lavapipe: no Debian bookworm entry found in apt sources; using stock Mesa" >&2
    return 1
  fi
  local keyring=/usr/share/keyrings/debian-archive-keyring.gpg
  {
    echo "Types: deb"
    echo "URIs: $uris"
    echo "Suites: bookworm-backports"
    echo "Components: main"
    [ -f "$keyring" ] && echo "Signed-By: $keyring"
  } | as_root "adding the bookworm-backports apt entry ($list)" tee "$list" >/dev/null
  apt_updated=0
}

if have_vulkan_driver; then
  echo "setup-lavapipe: a Vulkan driver is already present; nothing to install"
else
  codename=$(. /etc/os-release 2>/dev/null && echo "${VERSION_CODENAME:-}")
  if [ "$codename" = "bookworm" ] && backports_entry; then
    apt_install -t bookworm-backports mesa-vulkan-drivers libvulkan1
  else
    apt_install mesa-vulkan-drivers libvulkan1
  fi
fi

if [ "$want_models" -eq 1 ] && [ ! -d /usr/share/assimp/models/glTF2 ]; then
  apt_install assimp-testmodels
fi
