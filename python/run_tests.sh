#!/usr/bin/env bash
# Builds the Python package's abi3 wheel with maturin, installs it into a fresh virtualenv
# (maturin, pytest, numpy and pandas from PyPI) and runs python/tests against the CLI of
# the same checkout: the same state hashes, ROM predictions and messages.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
venv=target/python-venv
wheels=target/wheels
python=${PYTHON:-python3}
rm -rf "$venv" "$wheels"
"$python" -m venv "$venv"
"$venv/bin/pip" install --quiet --upgrade pip
"$venv/bin/pip" install --quiet "maturin>=1.5,<2" "pytest>=7" numpy pandas
# The CLI the tests compare with, as the test suite built it (every target: the same
# feature set, nothing rebuilt).
cargo build --release --workspace --all-targets
(cd python && "$root/$venv/bin/maturin" build --release --quiet -o "$root/$wheels")
"$venv/bin/pip" install --quiet "$wheels"/rockjoint-*.whl
# From outside python/, so that the installed package is imported, not the source folder.
cd "$root/target"
ROCKJOINT_CLI="$root/target/release/rockjoint" "$root/$venv/bin/pytest" -q "$root/python/tests"
