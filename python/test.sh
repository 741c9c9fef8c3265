#!/usr/bin/env bash
# Builds the Python package into a fresh virtual environment and runs its
# tests (against freud, and against the CLI built by `cargo build --release`).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
venv="${VOROCAGE_VENV:-$here/../target/python-venv}"
python3 -m venv "$venv"
"$venv/bin/pip" install -q --upgrade pip
"$venv/bin/pip" install -q maturin pytest numpy freud-analysis
rm -rf "$here/../target/wheels"
(cd "$here" && "$venv/bin/maturin" build --release -o "$here/../target/wheels")
"$venv/bin/pip" install -q --force-reinstall "$here"/../target/wheels/vorocage-*.whl
(cd "$here" && "$venv/bin/pytest" -q)
