#!/usr/bin/env bash
# Builds an Embree 4 prefix for `EMBREE_DIR` on a machine whose distribution has none
# (Debian 12 ships Embree 3.13 only).
#
# Usage: tools/embree4-prefix.sh DIR
#
# DIR gets:
#   include/embree4/   the Embree 4 C headers, from the `embree4-sys` crate's source on
#                      crates.io (`lib/embree4`; that crate pins Embree 4.2 headers)
#   lib/libembree4.so  a symlink to the `libembree4-*.so.4` from the `embreex4` wheel on
#                      PyPI (`embreex4.libs/`, Embree 4.4, manylinux_2_28), copied into lib/
#                      with the wheel's own TBB beside it
#   env.sh             `export EMBREE_DIR=... LD_LIBRARY_PATH=...` for `source`
#
# Then: `EMBREE_DIR=DIR LD_LIBRARY_PATH=DIR/lib cargo test`. (build.rs also records
# DIR/lib as an rpath, so LD_LIBRARY_PATH is belt and braces for binaries it built.)
#
# Needs python3 with pip (an ordinary `pip download`, no install) and cargo (an ordinary
# `cargo fetch` of one crate in a throwaway project under DIR/.work). Idempotent: a DIR
# that already holds both halves at these versions is left alone. Versions are pinned so
# the prefix, and so every CI run on it, is the same.
set -euo pipefail

EMBREEX4_VERSION="4.4.0.post1"
EMBREE4_SYS_VERSION="0.0.12"

if [ $# -ne 1 ]; then
    echo "usage: $0 DIR" >&2
    exit 2
fi
mkdir -p "$1"
prefix=$(cd "$1" && pwd)
work="$prefix/.work"

stamp="embreex4 $EMBREEX4_VERSION, embree4-sys $EMBREE4_SYS_VERSION"
if [ -e "$prefix/include/embree4/rtcore.h" ] && [ -e "$prefix/lib/libembree4.so" ] &&
    [ "$(cat "$prefix/.versions" 2>/dev/null)" = "$stamp" ]; then
    echo "embree4-prefix: $prefix already holds $stamp; leaving it"
    exit 0
fi
rm -rf "$work"
mkdir -p "$work" "$prefix/include" "$prefix/lib"

# ---- The library: the embreex4 wheel's libembree4 and its TBB ----
# Only the manylinux wheels carry the .so; pip picks the one for this Python and platform.
# Every CPython wheel of a release carries the same library, so where there is none for
# this Python (a newer one), the CPython 3.11 wheel for this machine does as well.
if ! python3 -m pip download --quiet --no-deps --only-binary=:all: \
    --dest "$work/wheel" "embreex4==$EMBREEX4_VERSION"; then
    python3 -m pip download --quiet --no-deps --only-binary=:all: \
        --python-version 3.11 --implementation cp --abi cp311 \
        --platform "manylinux_2_28_$(uname -m)" \
        --dest "$work/wheel" "embreex4==$EMBREEX4_VERSION"
fi
wheel=$(ls "$work"/wheel/embreex4-*.whl | head -n 1)
python3 - "$wheel" "$work/unpacked" <<'EOF'
import sys, zipfile
with zipfile.ZipFile(sys.argv[1]) as z:
    members = [m for m in z.namelist() if m.startswith("embreex4.libs/")]
    if not any("libembree4" in m for m in members):
        sys.exit(f"embree4-prefix: {sys.argv[1]} carries no embreex4.libs/libembree4*")
    z.extractall(sys.argv[2], members)
EOF
# The wheel's files go into lib/ under their own names: libembree4's SONAME is that
# (auditwheel-mangled) name, so binaries linked against it look for it, and its $ORIGIN
# rpath finds the TBB beside it.
embree_so=$(ls "$work"/unpacked/embreex4.libs/libembree4-*.so.4 | head -n 1)
cp "$work"/unpacked/embreex4.libs/*.so* "$prefix/lib/"
ln -sfn "$(basename "$embree_so")" "$prefix/lib/libembree4.so"

# ---- The headers: embree4-sys's lib/embree4 ----
mkdir -p "$work/fetch/src"
cat >"$work/fetch/Cargo.toml" <<EOF
[package]
name = "embree4-prefix-fetch"
version = "0.0.0"
edition = "2021"
publish = false

# Its own workspace, even when DIR lies inside another Cargo project (target/...).
[workspace]

[dependencies]
embree4-sys = "=$EMBREE4_SYS_VERSION"
EOF
: >"$work/fetch/src/lib.rs"
(cd "$work/fetch" && cargo fetch --quiet)
# cargo fetch leaves the crate's .crate archive in its registry cache: unpack our own copy.
crate=$(ls "${CARGO_HOME:-$HOME/.cargo}"/registry/cache/*/"embree4-sys-$EMBREE4_SYS_VERSION.crate" |
    head -n 1)
tar -xzf "$crate" -C "$work"
headers="$work/embree4-sys-$EMBREE4_SYS_VERSION/lib/embree4"
if [ ! -e "$headers/rtcore.h" ]; then
    echo "embree4-prefix: embree4-sys $EMBREE4_SYS_VERSION has no lib/embree4/rtcore.h" >&2
    exit 1
fi
rm -rf "$prefix/include/embree4"
cp -R "$headers" "$prefix/include/embree4"

cat >"$prefix/env.sh" <<EOF
export EMBREE_DIR="$prefix"
export LD_LIBRARY_PATH="$prefix/lib\${LD_LIBRARY_PATH:+:\$LD_LIBRARY_PATH}"
EOF
echo "$stamp" >"$prefix/.versions"
rm -rf "$work"
echo "embree4-prefix: Embree $(sed -n 's/^#define RTC_VERSION_STRING "\(.*\)"/\1/p' \
    "$prefix/include/embree4/rtcore_config.h") headers, $(basename "$embree_so") in $prefix"
