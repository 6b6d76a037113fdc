"""`Model.analyze()`: the command's JSON, and the arrays checked independently (SciPy)."""

import numpy as np
import pytest
import scipy.linalg

import hexaflex
from conftest import MODELS, args, load

DAMPED = ["examples/athena_modal_damping.toml", "examples/athena_clamped_beams.toml"]


@pytest.mark.parametrize("path", MODELS + DAMPED + ["examples/athena_ground_test.toml"])
def test_to_dict_is_analyze_json(cli_json, path):
    assert load(path).analyze().to_dict() == cli_json("analyze", "--json", *args(path))


def test_options_are_the_commands(cli_json):
    m = hexaflex.Model.paper_case()
    d = m.analyze(impulse=0.5, massless_legs=True).to_dict()
    assert d == cli_json("analyze", "--json", "--impulse", "0.5", "--massless-legs")


@pytest.mark.parametrize("path", MODELS + DAMPED)
def test_arrays_are_the_dicts_and_solve_the_eigenproblem(path):
    a = load(path).analyze()
    d = a.to_dict()
    K, M, Phi, f = a.stiffness, a.mass_matrix, a.mode_shapes, a.frequencies_hz
    assert K.shape == M.shape == Phi.shape == (6, 6)
    assert np.array_equal(K, np.array(d["stiffness"]))
    assert np.array_equal(M, np.array(d["mass_matrix"]))
    assert np.array_equal(Phi.T, np.array(d["mode_shapes"]))
    assert np.array_equal(f, np.array(d["frequencies_hz"]))
    # SciPy's generalised symmetric eigensolver, not hexaflex's.
    lam = scipy.linalg.eigh(K, M, eigvals_only=True)
    assert np.allclose(np.sqrt(lam) / (2 * np.pi), f, rtol=1e-9, atol=0)
    assert np.allclose(Phi.T @ M @ Phi, np.eye(6), atol=1e-9)
    assert np.allclose(K @ Phi, M @ Phi @ np.diag((2 * np.pi * f) ** 2), rtol=0, atol=1e-6 * np.abs(K).max())
    if d.get("damping_matrix") is None:
        assert a.damping_matrix is None
    else:
        assert np.array_equal(a.damping_matrix, np.array(d["damping_matrix"]))
