#!/usr/bin/env bash
# The test command. On a stock Debian 12 with no GPU it first installs what the tests need where
# it is missing (Mesa lavapipe from bookworm-backports, Debian's assimp-testmodels, Debian's
# python3-numpy for the NPY compatibility test, gcc as the linker), says in one line what it
# cannot install (Rust: see scripts/lib/prereq.sh; root or sudo), then runs the whole test suite
# on lavapipe, and the GPU tests again on Debian 12's stock Mesa 22.3. Extra arguments go to
# `cargo test`.
set -euo pipefail
cd "$(dirname "$0")/.."
. scripts/lib/prereq.sh

require_rust
scripts/setup-lavapipe.sh --test-models
# tests/cli/cli.rs runs this interpreter on the NPY files.
TUVCAST_PYTHON=$(numpy_python)
export TUVCAST_PYTHON
# GPU tests fail (not skip) when no adapter is found; select lavapipe unless told otherwise.
export WGPU_ADAPTER_NAME="${WGPU_ADAPTER_NAME:-llvmpipe}"
cargo test --locked "$@"
# The whole GPU suite again on Debian 12's stock Mesa 22.3 lavapipe, whose 65,535-loop-
# iteration limit per invocation the chunked dispatches and the BVH's budget must survive.
if why=$(scripts/with-stock-mesa.sh --available 2>&1); then
  scripts/with-stock-mesa.sh cargo test --locked --test gpu "$@"
  echo "test.sh: the GPU tests passed on Mesa 22.3 too"
else
  echo "test.sh: SKIPPED the Mesa 22.3 run: $why"
fi
