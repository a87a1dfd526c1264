#!/usr/bin/env bash
# Regenerates the reference fixtures in tests/fixtures/ from SciPy and
# python-control, in a venv at target/reference-venv (created if missing).
#
#     bash scripts/reference/run.sh
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="$root/target/reference-venv"

if [[ ! -x "$venv/bin/python" ]]; then
    echo "creating venv at $venv" >&2
    python3 -m venv "$venv"
fi
"$venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$here/requirements.txt"
"$venv/bin/python" "$here/generate.py"
"$venv/bin/python" "$here/lqg.py"
