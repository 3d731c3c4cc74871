#!/usr/bin/env bash
# Runs a command on Debian 12's stock Mesa 22.3 lavapipe, unpacked into target/stock-mesa/
# (nothing is installed system-wide). Mesa 22.3 silently ends a shader invocation after 65,535
# loop iterations; tuvcast must stay correct there, so the test script runs the GPU tests on it
# too.
#   scripts/with-stock-mesa.sh cargo test --test gpu
#   scripts/with-stock-mesa.sh --available   exit 0 if the driver can be had here, else print
#                                            why not and exit 3 (what test.sh reports)
# Where the driver cannot be had (not Debian 12, or the package cannot be downloaded), it says
# so on stderr and exits 3: it never runs the command on another driver, and never passes
# silently.
set -euo pipefail
cd "$(dirname "$0")/.."
dir=target/stock-mesa
icd="$PWD/$dir/lvp_icd.json"

unavailable() {
  echo "with-stock-mesa: $*; the Mesa 22.3 run is skipped" >&2
  exit 3
}

if [ ! -f "$icd" ]; then
  codename=$(. /etc/os-release 2>/dev/null && echo "${VERSION_CODENAME:-}")
  [ "$codename" = "bookworm" ] || unavailable "not Debian 12 (bookworm: this is '${codename:-unknown}')"
  command -v apt-get >/dev/null 2>&1 || unavailable "no apt-get"
  mkdir -p "$dir/deb"
  if ! (cd "$dir/deb" && apt-get download -qq mesa-vulkan-drivers/bookworm >/dev/null 2>../download.log); then
    unavailable "apt-get download mesa-vulkan-drivers/bookworm failed ($(tail -n 1 "$dir/download.log"))"
  fi
  deb=$(ls "$dir"/deb/mesa-vulkan-drivers_*.deb | head -n 1)
  dpkg -x "$deb" "$dir/root"
  lib=$(find "$PWD/$dir/root" -name 'libvulkan_lvp.so' | head -n 1)
  [ -n "$lib" ] || unavailable "libvulkan_lvp.so not found in $deb"
  cat > "$icd" <<JSON
{ "file_format_version": "1.0.0", "ICD": { "library_path": "$lib", "api_version": "1.1.230" } }
JSON
fi
if [ "${1:-}" = "--available" ]; then
  exit 0
fi
export VK_ICD_FILENAMES="$icd" VK_DRIVER_FILES="$icd"
export WGPU_ADAPTER_NAME="${WGPU_ADAPTER_NAME:-llvmpipe}"
exec "$@"
