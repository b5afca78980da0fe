#!/usr/bin/env bash
# CI's check of the x86-64-v3 variant (tools/build-x86-64-v3.sh): the baseline release
# binary hands a render to the variant (its render line says isa=x86-64-v3), and the
# variant's image agrees with the baseline's (EMBER_ISA=x86-64) on the default scene.
# Skips, saying so, on a CPU without x86-64-v3 (no variant is built there).
set -euo pipefail
cd "$(dirname "$0")/.."
target="${CARGO_TARGET_DIR:-target}"
bin="$target/release/ember"
cargo build --release --bin ember
tools/build-x86-64-v3.sh
if [ ! -x "$target/release/ember-x86-64-v3" ]; then
    echo "check-x86-64-v3: skipped: no x86-64-v3 variant on this CPU"
    exit 0
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
line=$("$bin" render scenes/cornell_box.xml --spp 4 --out "$out/v3" | grep '^rendered')
echo "$line"
case "$line" in
    *" isa=x86-64-v3"*) ;;
    *) echo "check-x86-64-v3: the baseline binary did not run the variant" >&2; exit 1 ;;
esac
line=$(EMBER_ISA=x86-64 "$bin" render scenes/cornell_box.xml --spp 4 --out "$out/base" | grep '^rendered')
echo "$line"
case "$line" in
    *" isa=x86-64"|*" isa=x86-64 "*) ;;
    *) echo "check-x86-64-v3: EMBER_ISA=x86-64 did not keep the baseline" >&2; exit 1 ;;
esac
if cmp -s "$out/v3/cornell_box.exr" "$out/base/cornell_box.exr"; then
    echo "check-x86-64-v3: images byte-identical"
else
    # Allowed to differ by rounding only (src/isa.rs: fused multiply-adds in glam).
    "$bin" compare "$out/v3/cornell_box.exr" "$out/base/cornell_box.exr" --max-mre 1e-4 --ratio-tol 1e-4
fi
