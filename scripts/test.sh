#!/usr/bin/env bash
# The test command: sets up a fresh Debian machine with no GPU (Mesa lavapipe, Debian's
# assimp-testmodels, numpy for the NPY compatibility test) where they are missing, then runs
# the whole test suite on lavapipe. Extra arguments go to `cargo test`.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/setup-lavapipe.sh --test-models
if ! python3 -c "import numpy" 2>/dev/null; then
  python3 -m pip install --quiet --disable-pip-version-check numpy
fi
# GPU tests fail (not skip) when no adapter is found; select lavapipe unless told otherwise.
export WGPU_ADAPTER_NAME="${WGPU_ADAPTER_NAME:-llvmpipe}"
cargo test --locked "$@"
# The whole GPU suite again on Debian 12's stock Mesa 22.3 lavapipe, whose 65,535-loop-
# iteration limit per invocation the chunked dispatches and the BVH's budget must survive.
scripts/with-stock-mesa.sh cargo test --locked --test gpu "$@"
