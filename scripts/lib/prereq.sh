# Sourced by the set-up scripts (setup-lavapipe.sh, test.sh, render-default.sh): what a stock
# Debian 12 lacks, said in one clear line each, and installed where the project can install it.
#   as_root WHAT CMD...  runs CMD as root (directly or through sudo), or stops saying why
#   apt_install PKG...   installs Debian packages, as root or through sudo; with neither, stops
#                        with one message naming the packages (nothing half-done)
#   require_rust         stops with one message when cargo/rustc is missing or older than
#                        Cargo.toml's rust-version (Debian 12's own rustc is 1.63); installs a
#                        C linker (gcc) where there is none, since rustc links through `cc`
#   numpy_python         prints a python3 that imports numpy, installing Debian's python3-numpy
#                        where none does (Debian's python3 refuses `pip install`: PEP 668)

prereq_die() {
  echo "tuvcast setup: $*" >&2
  exit 1
}

# Runs a command as root: directly when root, else through sudo; with neither, stops with one
# message saying what needed root ($1) and what to do.
as_root() {
  local what="$1"
  shift
  if [ "$(id -u)" -eq 0 ]; then
    "$@"
  elif command -v sudo >/dev/null 2>&1; then
    sudo "$@"
  else
    prereq_die "$what needs root, and this user ($(id -un)) is not root and has no sudo." \
      "Run the script as root, or install sudo (as root: apt-get install sudo; adduser $(id -un) sudo)."
  fi
}

apt_updated=0
apt_install() {
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null 2>&1 ||
      prereq_die "installing $* needs root, and this user ($(id -un)) is not root and has no sudo." \
        "Run the script as root, or install sudo (as root: apt-get install sudo; adduser $(id -un) sudo)," \
        "or install the packages yourself: apt-get install $*"
    sudo="sudo"
  fi
  if [ "$apt_updated" -eq 0 ]; then
    $sudo apt-get update -qq
    apt_updated=1
  fi
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq "$@"
}

# rust-version from Cargo.toml (run from the repository root).
required_rust() {
  sed -n 's/^rust-version *= *"\([0-9.]*\)".*/\1/p' Cargo.toml | head -n 1
}

# 0 when version $1 >= version $2 (dotted numbers).
version_at_least() {
  [ "$(printf '%s\n%s\n' "$2" "$1" | sort -V | head -n 1)" = "$2" ]
}

require_rust() {
  local need have how
  need=$(required_rust)
  how="Install it with rustup (https://rustup.rs): curl --proto '=https' --tlsv1.2 -sSf https://sh.rustup.rs | sh -s -- -y --profile minimal, then . \"\$HOME/.cargo/env\" (Debian 12's own rustc is 1.63, too old)."
  if ! command -v cargo >/dev/null 2>&1 || ! command -v rustc >/dev/null 2>&1; then
    prereq_die "tuvcast needs Rust $need or newer (cargo and rustc), and none is on PATH. $how"
  fi
  have=$(rustc --version | awk '{print $2}')
  if ! version_at_least "${have%%-*}" "$need"; then
    prereq_die "tuvcast needs Rust $need or newer; this rustc is $have ($(command -v rustc)). $how Or run: rustup update stable"
  fi
  if ! command -v cc >/dev/null 2>&1; then
    echo "tuvcast setup: no C linker (cc); installing gcc, which rustc links through" >&2
    apt_install gcc libc6-dev
  fi
}

numpy_python() {
  local py
  for py in "${TUVCAST_PYTHON:-}" python3 /usr/bin/python3; do
    [ -n "$py" ] || continue
    if "$py" -c "import numpy" >/dev/null 2>&1; then
      echo "$py"
      return 0
    fi
  done
  echo "tuvcast setup: no python3 with numpy; installing Debian's python3-numpy" >&2
  apt_install python3-numpy >&2
  /usr/bin/python3 -c "import numpy" >/dev/null 2>&1 ||
    prereq_die "python3-numpy was installed but /usr/bin/python3 cannot import numpy"
  echo /usr/bin/python3
}
