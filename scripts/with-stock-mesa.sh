#!/usr/bin/env bash
# Runs a command on Debian 12's stock Mesa 22.3 lavapipe, unpacked into target/stock-mesa/
# (nothing is installed system-wide). Mesa 22.3 silently ends a shader invocation after 65,535
# loop iterations; tuvcast must stay correct there, so the test script runs the GPU tests on it
# too. Prints a note and exits 0 where the package cannot be had (not Debian 12).
#   scripts/with-stock-mesa.sh cargo test --test gpu gpu_reference::
set -euo pipefail
cd "$(dirname "$0")/.."
dir=target/stock-mesa
icd="$PWD/$dir/lvp_icd.json"
if [ ! -f "$icd" ]; then
  codename=$(. /etc/os-release 2>/dev/null && echo "${VERSION_CODENAME:-}")
  if [ "$codename" != "bookworm" ]; then
    echo "with-stock-mesa: not Debian 12 (bookworm); skipping the Mesa 22.3 run" >&2
    exit 0
  fi
  mkdir -p "$dir/deb"
  (cd "$dir/deb" && apt-get download -qq mesa-vulkan-drivers/bookworm 2>/dev/null)
  dpkg -x "$dir"/deb/mesa-vulkan-drivers_*.deb "$dir/root"
  lib=$(find "$PWD/$dir/root" -name 'libvulkan_lvp.so' | head -n 1)
  [ -n "$lib" ] || { echo "with-stock-mesa: libvulkan_lvp.so not found in the package" >&2; exit 1; }
  cat > "$icd" <<JSON
{ "file_format_version": "1.0.0", "ICD": { "library_path": "$lib", "api_version": "1.1.230" } }
JSON
fi
export VK_ICD_FILENAMES="$icd" VK_DRIVER_FILES="$icd"
export WGPU_ADAPTER_NAME="${WGPU_ADAPTER_NAME:-llvmpipe}"
exec "$@"
