#!/usr/bin/env bash
# Runs a program on Mesa 26 lavapipe from Debian sid, unpacked into target/mesa26/ together with
# the sid glibc, LLVM and small libraries it needs (nothing is installed system-wide, no root).
# Mesa 26 compiles storage-buffer loads differently from Mesa 25 (scalar at uniform addresses,
# AVX2 gathers otherwise) and fuses WGSL `fma()`, so the kernels are measured and the GPU tests
# run on it too (issue 13).
#   scripts/with-mesa26.sh BINARY [ARGS...]   runs BINARY through the unpacked loader
#   scripts/with-mesa26.sh --available        exit 0 if the driver can be had here, else print
#                                             why not and exit 3 (as with-stock-mesa.sh)
# BINARY must be a program file (a test binary, target/release/tuvcast), not cargo or a script:
# the unpacked sid loader (`ld-linux-x86-64.so.2 --library-path ...`) applies to that one
# process, not to the programs it starts. For the GPU tests:
#   cargo test --test gpu --no-run     # prints "Executable tests/gpu/main.rs (PATH)"
#   scripts/with-mesa26.sh PATH [FILTER]
# A child process the program starts directly would run on the host's loader, where
# VK_ICD_FILENAMES still names only the sid driver, which does not load on the host's older
# glibc: it would find no adapter and fail, never run on another driver. So the script exports
# TUVCAST_SPAWN_THROUGH (itself): the tests start the CLI through it (tests/common/cli.rs), and
# so does `tuvcast bench cli`, so those children run on Mesa 26 too. Run that way (nested), it
# prints no banner and keeps the caller's working folder, as the child was asked to run.
#
# The packages come from the machine's own Debian mirror (the URI of its entry for its own
# release in /etc/apt/sources.list(.d)), suite sid, through a private apt configuration under
# target/mesa26/apt/: `apt-get download mesa-vulkan-drivers/sid` and its dependency closure.
# Where the driver cannot be had (not Debian on amd64, no such entry, sid's Mesa is not 26,
# the download fails), it says so on stderr and exits 3: it never runs the command on another
# driver, and never passes silently.
set -euo pipefail
self="$(cd "$(dirname "$0")" && pwd)/$(basename "$0")"
root="$(cd "$(dirname "$0")/.." && pwd)"
dir="$root/target/mesa26"
icd="$dir/lvp_icd.json"
libdir="$dir/root/usr/lib/x86_64-linux-gnu"
loader="$libdir/ld-linux-x86-64.so.2"

unavailable() {
  echo "with-mesa26: $*; the Mesa 26 run is skipped" >&2
  exit 3
}

# The URI and keyring of this machine's Debian entry for its own release (suite = codename),
# from deb822 `.sources` files or one-line `.list` files: printed as "URI KEYRING" (KEYRING may
# be empty). The first enabled `deb` entry wins.
debian_entry() {
  local codename="$1" f
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    awk -v want="$codename" 'BEGIN { RS = ""; FS = "\n" }
      {
        types = ""; uris = ""; suites = ""; key = ""; enabled = "yes"
        for (i = 1; i <= NF; i++) {
          line = $i
          if (line ~ /^#/ || line !~ /^[A-Za-z-]+:/) continue
          k = tolower(substr(line, 1, index(line, ":") - 1))
          v = substr(line, index(line, ":") + 1); gsub(/^[ \t]+|[ \t]+$/, "", v)
          if (k == "types") types = v; else if (k == "uris") uris = v
          else if (k == "suites") suites = v; else if (k == "signed-by") key = v
          else if (k == "enabled") enabled = tolower(v)
        }
        if (enabled == "no" || (" " types " ") !~ / deb /) next
        if ((" " suites " ") !~ (" " want " ")) next
        split(uris, u, " "); print u[1], key; exit
      }' "$f"
  done
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
    [ -f "$f" ] || continue
    awk -v want="$codename" '$1 == "deb" {
        key = ""; i = 2
        if ($2 ~ /^\[/) {
          for (; i <= NF; i++) {
            if ($i ~ /signed-by=/) { key = $i; sub(/.*signed-by=/, "", key); sub(/\]$/, "", key) }
            if ($i ~ /\]$/) { i++; break }
          }
        }
        if ($(i + 1) == want) { print $i, key; exit }
      }' "$f"
  done
}

fetch_mesa26() {
  local codename arch entry uri key apt version
  [ -r /etc/os-release ] || unavailable "no /etc/os-release"
  codename=$(. /etc/os-release && [ "${ID:-}" = debian ] && echo "${VERSION_CODENAME:-}" || true)
  [ -n "$codename" ] || unavailable "not Debian"
  command -v apt-get >/dev/null 2>&1 || unavailable "no apt-get"
  command -v dpkg >/dev/null 2>&1 || unavailable "no dpkg"
  arch=$(dpkg --print-architecture)
  [ "$arch" = amd64 ] || unavailable "not amd64 (this is $arch)"
  entry=$(debian_entry "$codename" | head -n 1)
  [ -n "$entry" ] || unavailable "no '$codename' entry in /etc/apt/sources.list(.d) to derive a sid entry from"
  uri=${entry%% *}
  key=${entry#* }
  [ "$key" != "$entry" ] || key=""
  [ -n "$key" ] || key=/usr/share/keyrings/debian-archive-keyring.gpg

  # A private apt: only the sid entry, an empty dpkg status (so nothing installed on the host
  # counts as satisfying a dependency), no hooks from the host's apt.conf.d.
  rm -rf "$dir/apt" "$dir/deb" "$dir/root"
  mkdir -p "$dir/apt/parts" "$dir/apt/prefs" "$dir/apt/state/lists/partial" \
    "$dir/apt/cache/archives/partial" "$dir/deb"
  : >"$dir/apt/status"
  echo "deb [signed-by=$key] $uri sid main" >"$dir/apt/sources.list"
  cat >"$dir/apt/apt.conf" <<'CONF'
#clear APT::Update::Post-Invoke-Success;
#clear APT::Update::Post-Invoke;
#clear DPkg::Post-Invoke;
#clear Acquire::IndexTargets::deb::DEP-11;
#clear Acquire::IndexTargets::deb::DEP-11-icons;
#clear Acquire::IndexTargets::deb::DEP-11-icons-small;
#clear Acquire::IndexTargets::deb::DEP-11-icons-hidpi;
Acquire::Languages "none";
CONF
  apt=(-c "$dir/apt/apt.conf"
    -o "Dir::Etc::SourceList=$dir/apt/sources.list"
    -o "Dir::Etc::SourceParts=$dir/apt/parts"
    -o "Dir::Etc::Preferences=$dir/apt/prefs/none"
    -o "Dir::Etc::PreferencesParts=$dir/apt/prefs"
    -o "Dir::State=$dir/apt/state"
    -o "Dir::State::status=$dir/apt/status"
    -o "Dir::Cache=$dir/apt/cache"
    -o "APT::Sandbox::User=$(id -un)"
    -o Debug::NoLocking=1)
  apt-get "${apt[@]}" update -qq >"$dir/download.log" 2>&1 ||
    unavailable "apt-get update of 'deb $uri sid main' failed ($(tail -n 1 "$dir/download.log"))"
  version=$(apt-cache "${apt[@]}" show --no-all-versions mesa-vulkan-drivers 2>/dev/null |
    sed -n 's/^Version: //p' | head -n 1)
  case "$version" in
    26.*) ;;
    *) unavailable "sid's mesa-vulkan-drivers is '${version:-missing}', not 26" ;;
  esac
  # The dependency closure (mesa-vulkan-drivers, libllvm*, libc6 and ~35 small libraries).
  local pkgs
  pkgs=$(apt-cache "${apt[@]}" depends --recurse --no-recommends --no-suggests --no-conflicts \
    --no-breaks --no-replaces --no-enhances mesa-vulkan-drivers | grep -v '^ ' | grep -v '^<' | sort -u)
  # shellcheck disable=SC2046 # one word per package
  (cd "$dir/deb" && apt-get "${apt[@]}" download -qq $(printf '%s/sid\n' $pkgs)) \
    >>"$dir/download.log" 2>&1 ||
    unavailable "apt-get download of sid's mesa-vulkan-drivers and its dependencies failed ($(tail -n 1 "$dir/download.log"))"
  local deb
  for deb in "$dir"/deb/*.deb; do
    dpkg -x "$deb" "$dir/root"
  done
  [ -x "$loader" ] || unavailable "no ld-linux-x86-64.so.2 in sid's libc6"
  [ -f "$libdir/libvulkan_lvp.so" ] || unavailable "no libvulkan_lvp.so in sid's mesa-vulkan-drivers"
  "$loader" --library-path "$libdir" /bin/true ||
    unavailable "sid's loader does not run here"
  echo "mesa-vulkan-drivers $version (Debian sid, from $uri)" >"$dir/version.txt"
  # Written last: its presence says the folder is complete.
  cat >"$icd.tmp" <<JSON
{ "file_format_version": "1.0.1", "ICD": { "library_path": "$libdir/libvulkan_lvp.so", "api_version": "1.4.0" } }
JSON
  mv "$icd.tmp" "$icd"
}

if [ ! -f "$icd" ]; then
  mkdir -p "$dir"
  # One download at a time where several runs start together.
  exec 9>"$dir/.lock"
  command -v flock >/dev/null 2>&1 && flock 9
  [ -f "$icd" ] || fetch_mesa26
fi
if [ "${1:-}" = "--available" ]; then
  exit 0
fi
[ $# -ge 1 ] || {
  echo "usage: scripts/with-mesa26.sh BINARY [ARGS...] | --available" >&2
  exit 2
}
bin=$(command -v "$1" || true)
case "$(basename "${bin:-x}")" in
  cargo | cargo-* | rustc | rustup) bin="" ;; # would build here and run its children on the host's loader
esac
if [ -z "$bin" ] || [ ! -f "$bin" ] || [ "$(head -c 4 "$bin" | od -An -c | tr -d ' ')" != '177ELF' ]; then
  echo "with-mesa26: '$1' is not a program file; the sid loader runs one binary, not cargo or a" \
    "script: build with 'cargo test --test gpu --no-run' (or 'cargo build --release') and pass" \
    "the printed binary" >&2
  exit 2
fi
bin=$(realpath "$bin")
shift
[ "${TUVCAST_SPAWN_THROUGH:-}" = "$self" ] || echo "with-mesa26: $(cat "$dir/version.txt")" >&2
export TUVCAST_SPAWN_THROUGH="$self"
export VK_ICD_FILENAMES="$icd" VK_DRIVER_FILES="$icd"
# The host's implicit layers (Mesa 25's device-select) are built for the host's libraries.
export VK_LOADER_LAYERS_DISABLE='~implicit~'
export WGPU_ADAPTER_NAME="${WGPU_ADAPTER_NAME:-llvmpipe}"
exec "$loader" --library-path "$libdir" "$bin" "$@"
