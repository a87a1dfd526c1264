#!/usr/bin/env bash
# Builds the quell Python package (crates/python) in a fresh venv under
# target/ and runs its pytest suite (crates/python/tests) there.
#
#   scripts/python/test.sh [pytest arguments…]
#
# Needs the Rust toolchain and Python ≥ 3.9 with venv and pip; everything
# else comes from PyPI: maturin (the build backend, fetched by pip), and
# numpy, scipy, python-control and pytest (the tests' references). The
# `quell` binary is built too: the tests compare run_study with the CLI's
# results.json. PYTHON picks the interpreter, QUELL_PYTHON_VENV the venv.
set -euo pipefail
cd "$(dirname "$0")/../.."
python="${PYTHON:-python3}"
venv="${QUELL_PYTHON_VENV:-target/python-venv}"

echo "== venv $venv (fresh)"
"$python" -m venv --clear "$venv"
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet -r scripts/reference/requirements.txt pytest

echo "== pip install ./crates/python (maturin builds the extension)"
"$venv/bin/python" -m pip install --quiet ./crates/python

echo "== the quell binary (the CLI the tests compare with)"
cargo build --quiet --release -p quell-cli --bin quell
export QUELL_CLI="$PWD/target/release/quell"

echo "== pytest crates/python/tests"
exec "$venv/bin/python" -m pytest -q crates/python/tests "$@"
