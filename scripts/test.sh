#!/usr/bin/env bash
# The test command. On a stock Debian 12 with no GPU it first installs what the tests need where
# it is missing (Mesa lavapipe from bookworm-backports, Debian's assimp-testmodels, Debian's
# python3-numpy for the NPY compatibility test, gcc as the linker), says in one line what it
# cannot install (Rust: see scripts/lib/prereq.sh; root or sudo), then runs the whole test suite
# on lavapipe, the Python package's tests (scripts/lib/python.sh), the GPU tests again on
# Debian 12's stock Mesa 22.3, and the GPU and CLI tests on Debian sid's Mesa 26 (each skipped
# with its reason where it cannot be had). Extra arguments go to `cargo test`.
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
# The Python package (python/, docs/python.md): its wheel built and installed in a venv under
# target/, its pytest suite run on lavapipe against the CLI just built (scripts/lib/python.sh).
. scripts/lib/python.sh
python_tests
# The whole GPU suite again on Debian 12's stock Mesa 22.3 lavapipe, whose 65,535-loop-
# iteration limit per invocation the chunked dispatches and the BVH's budget must survive.
if why=$(scripts/with-stock-mesa.sh --available 2>&1); then
  scripts/with-stock-mesa.sh cargo test --locked --test gpu "$@"
  echo "test.sh: the GPU tests passed on Mesa 22.3 too"
else
  echo "test.sh: SKIPPED the Mesa 22.3 run: $why"
fi
# The GPU and CLI tests again on Debian sid's Mesa 26 lavapipe (scripts/with-mesa26.sh, unpacked
# under target/mesa26/, nothing installed), whose fused fma and flushed subnormals the CPU
# mirrors must model, as they must a real GPU's (docs/drivers.md). Its loader runs one program,
# so the test binaries are built first and each is run through it; they start the CLI through
# it too (tests/common/cli.rs).
if why=$(scripts/with-mesa26.sh --available 2>&1); then
  # Only the test targets' executables: building the CLI tests also reports the tuvcast binary.
  bins=$(cargo test --locked --no-run --message-format=json --test gpu --test cli "$@" |
    grep '"kind":\["test"\]' | sed -n 's/.*"executable":"\([^"]*\)".*/\1/p')
  [ -n "$bins" ] || { echo "test.sh: no test binaries for the Mesa 26 run" >&2; exit 1; }
  for bin in $bins; do
    scripts/with-mesa26.sh "$bin"
  done
  echo "test.sh: the GPU and CLI tests passed on Mesa 26 too"
else
  echo "test.sh: SKIPPED the Mesa 26 run: $why"
fi
