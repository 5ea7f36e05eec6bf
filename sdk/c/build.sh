#!/usr/bin/env bash
# Builds a C controller against the esail-bench C library (docs/your-controller.md, "In C"):
#   sdk/c/build.sh SOURCE.c OUTPUT
# 1. cargo builds the library (libesail_sdk.a, crate sdk/c) in release, in cargo's target
#    directory (CARGO_TARGET_DIR or the workspace's target/);
# 2. the system C compiler ($CC, default cc) compiles SOURCE.c against sdk/c/include and
#    links the library statically: OUTPUT needs nothing at run time but libc.
# Floating-point contraction is off (-ffp-contract=off), as in Rust: the template's commands
# then equal the built-in law's bit for bit. Extra flags: CFLAGS (e.g. CFLAGS=-O3).
set -euo pipefail

if [ $# -ne 2 ]; then
    echo "usage: $0 SOURCE.c OUTPUT   (builds the C library with cargo, then SOURCE.c against it)" >&2
    exit 2
fi
source_file=$1
output=$2
sdk=$(cd "$(dirname "$0")" && pwd)
cargo=${CARGO:-cargo}
cc=${CC:-cc}

if [ ! -f "$source_file" ]; then
    echo "error: $source_file: no such file" >&2
    exit 2
fi
if ! command -v "$cc" >/dev/null 2>&1; then
    echo "error: no C compiler: '$cc' is not on PATH (install gcc or clang, or set CC)" >&2
    exit 1
fi

"$cargo" build --release --quiet --manifest-path "$sdk/Cargo.toml" -p esail-sdk-c
target=$("$cargo" metadata --format-version 1 --no-deps --manifest-path "$sdk/Cargo.toml" \
    | sed -n 's/.*"target_directory":"\([^"]*\)".*/\1/p')
library="$target/release/libesail_sdk.a"
if [ ! -f "$library" ]; then
    echo "error: $library missing after the cargo build" >&2
    exit 1
fi

mkdir -p "$(dirname "$output")"
# Written beside OUTPUT, then renamed: a program running from OUTPUT is never half-written.
partial="$output.partial.$$"
# The system libraries a Rust static library needs (rustc --print native-static-libs).
# shellcheck disable=SC2086
"$cc" -std=c11 -O2 -ffp-contract=off -Wall -Wextra ${CFLAGS:-} -I "$sdk/include" \
    "$source_file" "$library" -lgcc_s -lutil -lrt -lpthread -lm -ldl -lc -o "$partial"
mv -f "$partial" "$output"
