"""The notebook-style example runs top to bottom and writes its figures."""

import os
import subprocess
import sys

import pytest

from conftest import REPO

pytest.importorskip("matplotlib", reason="matplotlib is not installed (pip install matplotlib)")
pytest.importorskip("control", reason="python-control is not installed (pip install control)")


def test_the_notebook_example_runs(tmp_path):
    env = dict(os.environ, HEXAFLEX_FIGURES=str(tmp_path))
    p = subprocess.run(
        [sys.executable, str(REPO / "examples" / "python_notebook.py")],
        capture_output=True, text=True, env=env, timeout=600,
    )
    assert p.returncode == 0, p.stderr
    for name in ["bode_fx_x.png", "first_frequency.png", "montecarlo_mode1.png"]:
        assert (tmp_path / name).stat().st_size > 1000, name
    assert (tmp_path / "paper-report" / "index.html").stat().st_size > 10000
