#!/usr/bin/env bash
# Builds the seed corpora and runs tuvcast's cargo-fuzz targets (fuzz/), one at a time.
#
#   scripts/fuzz.sh --check             type-check both targets against the main crate's
#                                       target/ (fast; what CI runs on every change)
#   scripts/fuzz.sh --build-only        build both targets with the sanitizer, as fuzzing does
#   scripts/fuzz.sh [SECONDS] [TARGET…] seed, then fuzz each target for SECONDS (default 600)
#
# Needs `cargo install cargo-fuzz`. The toolchain is stable, so RUSTC_BOOTSTRAP=1 lets
# cargo-fuzz use the nightly-only flags it needs (-Zsanitizer=address). Seeds come from
# assets/** and /usr/share/assimp/models/glTF2/** (where installed), into fuzz/corpus/<target>/,
# which is git-ignored; crashes land in fuzz/artifacts/<target>/.
set -euo pipefail
cd "$(dirname "$0")/.."
export RUSTC_BOOTSTRAP=1

if [[ "${1:-}" == "--check" ]]; then
    # Same dependency versions as the main crate (compare the two Cargo.lock files), so the
    # main target/ dir's checked dependencies are reused: only libfuzzer-sys and the targets
    # are compiled.
    exec env -u RUSTC_BOOTSTRAP CARGO_TARGET_DIR="$PWD/target" \
        cargo check --manifest-path fuzz/Cargo.toml --bins
fi
if [[ "${1:-}" == "--build-only" ]]; then
    cd fuzz && exec cargo fuzz build
fi

secs="${1:-600}"
shift || true
targets=("$@")
[[ ${#targets[@]} -gt 0 ]] || targets=(load prepare)

seed() {
    local dir="fuzz/corpus/$1"
    mkdir -p "$dir"
    local roots=(assets)
    [[ -d /usr/share/assimp/models/glTF2 ]] && roots+=(/usr/share/assimp/models/glTF2)
    # Only self-contained files: .glb and .gltf (external .bin files are refused without a base
    # folder, so they add nothing). Files above 1 MiB are skipped (libFuzzer's -max_len).
    find "${roots[@]}" -type f \( -name '*.gltf' -o -name '*.glb' \) -size -1024k -print0 |
        while IFS= read -r -d '' f; do
            cp -f "$f" "$dir/$(echo "$f" | tr '/ ' '__')"
        done
    echo "seeded $dir: $(ls "$dir" | wc -l) files"
}

(cd fuzz && cargo fuzz build)
for t in "${targets[@]}"; do
    seed "$t"
    mkdir -p "fuzz/artifacts/$t"
    (cd fuzz && cargo fuzz run "$t" -- \
        -max_total_time="$secs" -rss_limit_mb=2048 -timeout=10 \
        -print_final_stats=1 2>&1 | tee "artifacts/$t/last-run.log")
done
