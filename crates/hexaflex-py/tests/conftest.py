"""Shared fixtures: the repository, the ``hexaflex`` command to compare with, the models."""

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[3]
EXAMPLES = REPO / "examples"


def _command() -> Path:
    """The built ``hexaflex`` binary: $HEXAFLEX_BIN, else target/debug or target/release."""
    given = os.environ.get("HEXAFLEX_BIN")
    candidates = [Path(given)] if given else [
        REPO / "target" / "debug" / "hexaflex",
        REPO / "target" / "release" / "hexaflex",
    ]
    for c in candidates:
        if c.is_file() and os.access(c, os.X_OK):
            return c
    raise RuntimeError(
        "the hexaflex command is not built: run `cargo build -p hexaflex-cli` "
        "(or set HEXAFLEX_BIN); the tests compare the package with it"
    )


@pytest.fixture(scope="session")
def cli():
    """Runs ``hexaflex ARGS`` (working directory: the repository): (exit code, stdout, stderr)."""
    binary = _command()

    def run(*args: str):
        p = subprocess.run(
            [str(binary), *args], cwd=REPO, capture_output=True, text=True, timeout=600
        )
        return p.returncode, p.stdout, p.stderr

    return run


@pytest.fixture(scope="session")
def cli_json(cli):
    """Runs ``hexaflex ARGS`` that must succeed and print JSON; the parsed JSON."""

    def run(*args: str):
        code, out, err = cli(*args)
        assert code == 0, err
        return json.loads(out)

    return run


@pytest.fixture(autouse=True)
def _in_repository(monkeypatch):
    """Paths as the command is given them: relative to the repository."""
    monkeypatch.chdir(REPO)


# The paper's case (built in, and as a file) and a 6-6 example, not the paper's.
MODELS = [None, "examples/gough66.toml"]


def load(path):
    import hexaflex

    return hexaflex.Model.paper_case() if path is None else hexaflex.Model.from_file(path)


def args(path):
    """The command's model argument: none for the built-in case."""
    return [] if path is None else [path]
