#!/usr/bin/env bash
# Builds Ember for x86-64-v3 (AVX2, FMA, BMI1/2, F16C, LZCNT, MOVBE) and puts the binary
# beside the baseline release build as target/release/ember-x86-64-v3, where a baseline
# `ember` started on a CPU with those features runs it in its place (src/isa.rs says why
# and when). On a CPU without them it builds nothing: the variant would never run.
#
# Usage: tools/build-x86-64-v3.sh   (honours CARGO_TARGET_DIR and extra RUSTFLAGS)
set -euo pipefail
cd "$(dirname "$0")/.."
flags=$(grep -m1 '^flags' /proc/cpuinfo || true)
for f in avx avx2 fma bmi1 bmi2 f16c abm movbe xsave; do
    if ! grep -qw "$f" <<<"$flags"; then
        echo "build-x86-64-v3: this CPU lacks $f; not building the x86-64-v3 variant"
        exit 0
    fi
done
target="${CARGO_TARGET_DIR:-target}"
RUSTFLAGS="${RUSTFLAGS:-} -C target-cpu=x86-64-v3" \
    cargo build --release --bin ember --target-dir "$target/x86-64-v3"
mkdir -p "$target/release"
# Copied under a temporary name and renamed: a render starting meanwhile sees the old
# file or the new one, never half of one. The copy's time stamp is now, so the variant
# is no older than the baseline built before it.
cp "$target/x86-64-v3/release/ember" "$target/release/.ember-x86-64-v3.tmp"
mv -f "$target/release/.ember-x86-64-v3.tmp" "$target/release/ember-x86-64-v3"
echo "build-x86-64-v3: $target/release/ember-x86-64-v3"
