#!/usr/bin/env bash
# The main job: sets up a fresh Debian machine with no GPU (Mesa lavapipe) where needed, then
# renders the bundled default scene (assets/default.glb) into out/ (or the folder given).
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/setup-lavapipe.sh
export WGPU_ADAPTER_NAME="${WGPU_ADAPTER_NAME:-llvmpipe}"
cargo run --locked --release -- render -o "${1:-out}"
