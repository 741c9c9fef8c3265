#!/usr/bin/env bash
# Regenerates validation/STABILITY.md and the speed-against-accuracy chart
# validation/speed-accuracy.svg (with its numbers in .csv): builds the
# validation programs, then runs every method on every input family (a few
# minutes: the naive baseline hangs on some families until the 60 s limit).
set -euo pipefail
cd "$(dirname "$0")/.."
bash validation/build.sh
cargo build --release
./target/release/vorocage verify --against validation/bin --stability validation/STABILITY.md \
    --chart validation/speed-accuracy.svg
