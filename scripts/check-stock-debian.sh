#!/usr/bin/env bash
# Checks the README's two commands on a stock Debian 12, outside CI: builds a minimal Debian 12
# (debootstrap --variant=minbase bookworm) under target/stock-debian/, and inside it, with this
# checkout bind-mounted at the same path:
#   1. with no Rust on PATH, scripts/render-default.sh must stop with the one-line Rust message;
#   2. as a user who is neither root nor has sudo, scripts/test.sh must stop with the one-line
#      root message (a stand-in rustc 1.95 gets it past the Rust check);
#   3. as root, scripts/render-default.sh and then scripts/test.sh must pass, installing what
#      they need (gcc, Mesa lavapipe from bookworm-backports, assimp-testmodels,
#      python3-numpy). A stock Debian 12 has no Rust that can build tuvcast (its rustc is 1.63,
#      and step 1 checks that the scripts say so), so this host's rustup toolchain is
#      bind-mounted (at the same paths), as a user would have installed it by following that
#      message.
# Needs root, debootstrap and network access. Logs go to target/stock-debian/*.log.
#   scripts/check-stock-debian.sh
set -euo pipefail
cd "$(dirname "$0")/.."
[ "$(id -u)" -eq 0 ] || { echo "check-stock-debian: needs root (debootstrap, chroot)" >&2; exit 2; }
command -v debootstrap >/dev/null || { echo "check-stock-debian: apt-get install debootstrap" >&2; exit 2; }
base="$PWD/target/stock-debian"
root="$base/root"
repo="$PWD"
if [ ! -x "$root/bin/bash" ]; then
  mkdir -p "$root"
  debootstrap --variant=minbase bookworm "$root" >"$base/debootstrap.log" 2>&1
fi
cargo_home="${CARGO_HOME:-$HOME/.cargo}"
rustup_home="${RUSTUP_HOME:-$HOME/.rustup}"
mounts=()
bind() {
  mkdir -p "$root$2"
  mount --bind "$1" "$root$2"
  mounts+=("$root$2")
}
cleanup() {
  local i
  for ((i = ${#mounts[@]} - 1; i >= 0; i--)); do umount "${mounts[$i]}" || true; done
}
trap cleanup EXIT
bind "$repo" "$repo"
# At the same paths as here, so that cargo in the root builds the same artefacts as this host
# (the registry's paths are in them) and reuses this checkout's target/ instead of clobbering it.
bind "$cargo_home" "$cargo_home"
bind "$rustup_home" "$rustup_home"
bind /dev /dev
mkdir -p "$root/proc" && mount -t proc proc "$root/proc" && mounts+=("$root/proc")
cp /etc/resolv.conf "$root/etc/resolv.conf"
in_root() { chroot "$root" env -i HOME=/root LANG=C.UTF-8 PATH=/usr/sbin:/usr/bin:/sbin:/bin "$@"; }
fail=0
expect_message() {
  local what="$1" pattern="$2" log="$3"
  shift 3
  if "$@" >"$log" 2>&1; then
    echo "FAIL: $what: the script passed"; fail=1
  elif grep -q "$pattern" "$log"; then
    echo "ok: $what: $(grep "$pattern" "$log" | head -n 1 | cut -c1-120)…"
  else
    echo "FAIL: $what: no '$pattern' in $log"; fail=1
  fi
}
expect_message "no Rust" "needs Rust" "$base/no-rust.log" \
  in_root PATH=/usr/bin:/bin bash -c "cd '$repo' && scripts/render-default.sh"
mkdir -p "$root/opt/stand-in"
printf '#!/bin/sh\necho "rustc 1.95.0 (stand-in)"\n' >"$root/opt/stand-in/rustc"
printf '#!/bin/sh\nexit 0\n' >"$root/opt/stand-in/cargo"
chmod +x "$root"/opt/stand-in/*
in_root id -u tester >/dev/null 2>&1 || in_root useradd -m tester
if in_root bash -c 'command -v cc' >/dev/null; then
  # An earlier run installed what the scripts need, so a user without root has nothing left to
  # install: the check needs a fresh root.
  echo "skipped: not root, no sudo (needs a fresh chroot: rm -rf $base)"
else
  expect_message "not root, no sudo" "needs root" "$base/no-root.log" \
    in_root su tester -c "env -i HOME=/home/tester PATH=/opt/stand-in:/usr/bin:/bin bash -c 'cd $repo && scripts/test.sh'"
fi
rust_env=(PATH="$cargo_home/bin:/usr/sbin:/usr/bin:/sbin:/bin" CARGO_HOME="$cargo_home" RUSTUP_HOME="$rustup_home")
for cmd in render-default.sh test.sh; do
  if in_root "${rust_env[@]}" bash -c "cd '$repo' && scripts/$cmd" >"$base/$cmd.log" 2>&1; then
    echo "ok: scripts/$cmd as root on a stock Debian 12 ($(grep -E 'tuvcast:|test.sh:' "$base/$cmd.log" | tail -n 1 | cut -c1-100))"
  else
    echo "FAIL: scripts/$cmd (log: $base/$cmd.log)"; fail=1
  fi
done
exit $fail
