"""pose, check, sweep and sensitivity: the commands' JSON, and closed forms."""

import json

import numpy as np
import pytest

import hexaflex
from conftest import MODELS, args, load


@pytest.mark.parametrize("path", MODELS)
def test_pose_is_the_commands_and_its_legs_are_the_geometry(cli_json, path):
    m = load(path)
    t, r = [0.002, -0.001, 0.003], [0.1, -0.2, 0.3]
    d = m.pose(translation=t, rotation_deg=r)
    assert d == cli_json("pose", "--json", "--translation", "0.002,-0.001,0.003", "--rotation-deg", "0.1,-0.2,0.3", *args(path))
    # The legs at the pose, from the home geometry: p' = o + t + R (p - o).
    Rotation = pytest.importorskip("scipy.spatial.transform").Rotation
    g = m.analyze().to_dict()["geometry"]
    o = np.array(d["reference_point"])
    R = Rotation.from_rotvec(np.radians(r)).as_matrix()
    p = o + np.array(t) + (np.array(g["platform_points"]) - o) @ R.T
    lengths = np.linalg.norm(p - np.array(g["base_points"]), axis=1)
    assert np.allclose(d["leg_lengths_m"], lengths, rtol=1e-12)
    # At the home pose, the pose's K is the analysis's.
    home = m.pose()
    assert np.allclose(home["stiffness"], m.analyze().stiffness, rtol=1e-12, atol=1e-6)


@pytest.mark.parametrize("path", [None, "examples/spacecraft.toml"])
def test_check_is_the_commands(cli, path):
    code, out, err = cli("check", "--json", *args(path))
    d = load(path).check()
    assert d == json.loads(out)
    assert (code == 0) == d["passed"]


def test_sweep_is_the_commands_and_follows_sqrt_e(cli_json):
    for path in MODELS:
        key = "legs.youngs_modulus" if path is None else "legs.stiffness"
        m = load(path)
        v = m.value(key)
        spec = f"{key}={v}:{4 * v}:4"
        d = m.sweep([spec])
        assert d == cli_json("sweep", "--json", "--param", spec, *args(path))
        f = np.array([p["result"]["frequencies_hz"] for p in d["points"]])
        scale = np.sqrt(np.array([p["values"][0] for p in d["points"]]) / v)
        assert np.allclose(f, f[0] * scale[:, None], rtol=1e-12)
    two = hexaflex.Model.paper_case().sweep(["platform.mass=8:12:3", "legs.youngs_modulus=60e9:80e9:2"])
    assert len(two["points"]) == 6


def test_sensitivity_is_the_commands_and_half_for_the_leg_modulus(cli_json):
    m = hexaflex.Model.paper_case()
    d = m.sensitivity()
    assert d == cli_json("sensitivity", "--json")
    checked = m.sensitivity(check=True)
    assert checked == cli_json("sensitivity", "--json", "--check")
    assert checked["check"]["passed"]
    # Axial legs: K is proportional to E, f to sqrt(E), so (E / f) df/dE = 1/2 for every mode.
    e = next(p for p in d["parameters"] if p["key"] == "legs.youngs_modulus")
    assert np.allclose(e["normalised"], 0.5, rtol=1e-9)
    g = load("examples/gough66.toml").sensitivity()
    assert g == cli_json("sensitivity", "--json", "examples/gough66.toml")


def test_bad_study_options_raise_model_error():
    m = hexaflex.Model.paper_case()
    with pytest.raises(hexaflex.ModelError):
        m.sweep(["legs.youngs_modulus=1:2"])
    with pytest.raises(hexaflex.ModelError, match="unknown parameter"):
        m.sweep(["legs.nothing=1:2:3"])
    with pytest.raises(hexaflex.ModelError):
        m.pose(translation=[float("nan"), 0, 0])
    with pytest.raises(hexaflex.ModelError, match="tolerance"):
        m.sensitivity(check=True, tolerance=-1)


def test_a_free_base_has_the_whole_model_s_sensitivities(cli_json):
    m = hexaflex.Model.from_file("examples/spacecraft.toml")
    d = m.sensitivity()
    assert d == cli_json("sensitivity", "--json", "examples/spacecraft.toml")
    assert np.allclose(d["frequencies_hz"], m.analyze().frequencies_hz, rtol=1e-12)
    assert any(p["key"].startswith("base.") for p in d["parameters"])
