#!/usr/bin/env bash
# Quick start, step 1: install what Ember needs on Debian 12 or 13 (Embree, libclang for
# bindgen, pkg-config), build Ember (the portable build, and on a CPU with AVX2/FMA the
# x86-64-v3 variant it hands renders to: tools/build-x86-64-v3.sh) and render the default
# scene into out/.
set -euo pipefail
cd "$(dirname "$0")"
if ! command -v cargo >/dev/null 2>&1; then
    echo "error: cargo not found; install a Rust toolchain (rustup, Rust 1.89 or newer) first" >&2
    exit 1
fi
# Debian's own rustc (1.63 on Debian 12, 1.85 on 13) is too old: say so before building.
rustc_minor=$(rustc --version | sed -n 's/^rustc 1\.\([0-9]*\).*/\1/p')
if [ -n "$rustc_minor" ] && [ "$rustc_minor" -lt 89 ]; then
    echo "error: $(rustc --version) is too old; Ember needs Rust 1.89 or newer (rustup update)" >&2
    exit 1
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update
$SUDO apt-get install -y libembree-dev libclang-dev pkg-config
cargo build --release
tools/build-x86-64-v3.sh
target/release/ember render scenes/cornell_box.xml --out out
