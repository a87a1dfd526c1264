"""Shared fixtures: the repository's paths and the quell CLI to compare with."""

import os
import pathlib
import subprocess

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
EXAMPLES = ROOT / "docs" / "examples"
PAPER = EXAMPLES / "paper.json"


@pytest.fixture(scope="session")
def quell_cli():
    """The `quell` binary: $QUELL_CLI (scripts/python/test.sh builds it), else built here."""
    path = os.environ.get("QUELL_CLI")
    if not path:
        subprocess.run(
            ["cargo", "build", "--quiet", "--release", "-p", "quell-cli", "--bin", "quell"], cwd=ROOT, check=True
        )
        path = str(ROOT / "target" / "release" / "quell")
    assert os.access(path, os.X_OK), f"no quell binary at {path}"
    return path
