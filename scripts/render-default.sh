#!/usr/bin/env bash
# The main job: on a stock Debian 12 with no GPU it first installs Mesa lavapipe (and gcc as the
# linker) where missing, says in one line what it cannot install (Rust, root or sudo: see
# scripts/lib/prereq.sh), then renders the bundled default scene (assets/default.glb) into out/
# (or the folder given).
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lib/prereq.sh

require_rust
scripts/setup-lavapipe.sh
export WGPU_ADAPTER_NAME="${WGPU_ADAPTER_NAME:-llvmpipe}"
cargo run --locked --release -- render -o "${1:-out}"
