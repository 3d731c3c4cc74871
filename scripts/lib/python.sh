# Sourced by scripts/test.sh (after scripts/lib/prereq.sh): the Python package's test step.
#   python_tests   makes a venv under the target directory with Debian's python3 (python3-venv
#                  installed where missing: Debian's own python3 refuses `pip install`, PEP
#                  668), installs maturin, pytest, numpy and ray there, builds the wheel of
#                  python/ with the dev profile (the dependencies the Rust tests built are
#                  reused: python/Cargo.toml has the root's profiles and versions), installs
#                  it, and runs pytest on python/tests against the CLI the Rust tests built.

# The versions the tests were written against; newer ones are fine for users.
PYTHON_TEST_PACKAGES="maturin==1.16.0 pytest==9.2.0 numpy==2.4.6 ray==2.60.0"

python_tests() {
  local target="${CARGO_TARGET_DIR:-target}" py=/usr/bin/python3 venv wheels
  [ -x "$py" ] || py=$(command -v python3) || prereq_die "no python3 for the Python package's tests; apt-get install python3"
  if ! "$py" -c "import ensurepip, venv" >/dev/null 2>&1; then
    echo "tuvcast setup: $py has no venv module; installing Debian's python3-venv" >&2
    apt_install python3-venv
  fi
  venv="$target/py-venv"
  if [ ! -x "$venv/bin/python" ]; then
    "$py" -m venv "$venv"
  fi
  "$venv/bin/python" -m pip install -q --disable-pip-version-check $PYTHON_TEST_PACKAGES
  wheels="$target/py-wheels"
  rm -rf "$wheels"
  "$venv/bin/maturin" build --quiet --locked --profile dev -i "$venv/bin/python" -o "$wheels"
  "$venv/bin/python" -m pip install -q --disable-pip-version-check --force-reinstall --no-deps "$wheels"/tuvcast-*.whl
  # Ray's usage statistics would be sent over the network: off.
  RAY_USAGE_STATS_ENABLED=0 TUVCAST_BIN="${TUVCAST_BIN:-$target/debug/tuvcast}" \
    "$venv/bin/python" -m pytest -q python/tests
}
