#!/bin/sh
# Writes what the README and docs/ show that a command can write:
#   * docs/images/{depth,bary,ids}.png: the bundled scene (assets/default.glb) rendered by the
#     release binary, the previews `tuvcast render` writes;
#   * every generated table (`<!-- begin generated: NAME -->` regions) in README.md and docs/*.md,
#     re-rendered from the committed JSON by `tuvcast bench tables` (src/cli/bench/docs_tables.rs);
#   * with --benches, first the benchmarks themselves, which rewrite that JSON and the charts
#     (docs/crossover.*, docs/speed_vs_accuracy.*, ...): heavy, about an hour on 2 cores, and
#     the methods bench needs Debian's assimp-testmodels (scripts/setup-lavapipe.sh
#     --test-models); bench_kernel_mesa22.json needs scripts/with-stock-mesa.sh.
# Usage: scripts/docs.sh [--benches]
set -eu
cd "$(dirname "$0")/.."
benches=0
for a in "$@"; do
    case "$a" in
        --benches) benches=1 ;;
        *) echo "usage: scripts/docs.sh [--benches]" >&2; exit 2 ;;
    esac
done
cargo build --release --quiet
bin="${CARGO_TARGET_DIR:-target}/release/tuvcast"
export WGPU_ADAPTER_NAME="${WGPU_ADAPTER_NAME:-llvmpipe}"

if [ "$benches" = 1 ]; then
    "$bin" bench crossover --min 4 --max 64 --repeat 9 --out docs
    "$bin" bench methods --width 128 --height 96 --repeat 5 \
        --real-dir tests/conformance --real-dir /usr/share/assimp/models/glTF2 --out docs
    "$bin" bench candidates --width 128 --height 96 --repeat 301 \
        --real-dir tests/conformance --real-dir /usr/share/assimp/models/glTF2 --out docs
    "$bin" bench kernel --method mt97 --repeat 5 --json docs/bench_kernel_mesa25.json
    scripts/with-stock-mesa.sh "$bin" bench kernel --method mt97 --repeat 5 \
        --json docs/bench_kernel_mesa22.json
    "$bin" bench accel --ray-query --scenes sphere-1k,sphere-100k,sphere-1m,soup-100k \
        --crossover --width 1024 --height 768 --repeat 5 --rq-timeout-s 60 \
        --json docs/ray_query.json
    "$bin" bench instancing --repeat 11 --out docs
fi

# The bundled scene through its own camera; the previews are deterministic on one adapter.
out="${CARGO_TARGET_DIR:-target}/docs-render"
"$bin" render -o "$out" --width 320 --height 240
mkdir -p docs/images
for f in depth.png bary.png ids.png; do
    cp "$out/$f" "docs/images/$f"
done

"$bin" bench tables
"$bin" bench tables --check
