#!/usr/bin/env bash
# The README's test command: the whole suite with Embree, then the pure-Rust build
# (`--no-default-features`, no Embree, no libclang).
set -euo pipefail
cd "$(dirname "$0")"
cargo test
cargo test --no-default-features
# Every intra-doc link resolves (the docs state the guarantees; a dead link hides one).
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps
# And so do the private items' (public docs must not link to them, which the line above checks).
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --document-private-items
