"""State space, two-port and Bode: the command's export, python-control and SciPy."""

import numpy as np
import pytest

import hexaflex
from conftest import MODELS, args, load

control = pytest.importorskip("control", reason="python-control is not installed (pip install control)")
signal = pytest.importorskip("scipy.signal", reason="SciPy is not installed (pip install scipy)")


@pytest.mark.parametrize("path", MODELS + ["examples/athena_modal_damping.toml"])
@pytest.mark.parametrize("realization", ["auto", "physical"])
def test_state_space_is_the_commands_export(cli_json, path, realization):
    ss = load(path).state_space(realization=realization)
    e = cli_json("export", "--format", "json", "--realization", realization, *args(path))
    for name in "ABCD":
        assert np.array_equal(getattr(ss, name), np.array(e[name], dtype=float).reshape(getattr(ss, name).shape)), name
    assert ss.state_names == e["states"]
    assert ss.input_names == e["inputs"] and ss.output_names == e["outputs"]
    assert ss.realization == e["realization"]


@pytest.mark.parametrize("path", MODELS + ["examples/athena_modal_damping.toml"])
@pytest.mark.parametrize("realization", ["auto", "physical"])
def test_python_control_frequency_response_is_bode(path, realization):
    m = load(path)
    ss = m.state_space(inputs=["fx", "tz", "fz"], outputs=["x", "rz", "z", "ry"], realization=realization)
    sys = ss.to_control()
    assert list(sys.input_labels) == ss.input_names
    assert list(sys.output_labels) == ss.output_names
    f0 = m.analyze().frequencies_hz
    # Between and around the natural frequencies, never on one.
    # (python-control returns the response on the sorted grid.)
    f = np.sort(np.concatenate([np.geomspace(1.0, 3 * f0[-1], 97), 0.97 * f0, 1.03 * f0]))
    resp = control.frequency_response(sys, 2 * np.pi * f)
    H = np.asarray(resp.complex)  # outputs x inputs x frequencies
    # Couplings that vanish by symmetry are round-off of the largest response: the absolute
    # tolerance is relative to it.
    scale = np.abs(H).max()
    for i, inp in enumerate(ss.input_names):
        for o, out in enumerate(ss.output_names):
            h = m.bode(inp, out, f)
            assert np.allclose(H[o, i], h, rtol=1e-6, atol=1e-9 * scale), (inp, out)
    # SciPy's StateSpace holds the same matrices; its response, C (jw I - A)^-1 B + D solved by
    # NumPy (scipy.signal.freqresp goes through a badly conditioned transfer function).
    sp = ss.to_scipy()
    assert isinstance(sp, signal.StateSpace)
    assert all(np.array_equal(getattr(sp, n), getattr(ss, n)) for n in "ABCD")
    n = sp.A.shape[0]
    h = m.bode("tz", "rz", f)
    H = [sp.C[1] @ np.linalg.solve(2j * np.pi * fk * np.eye(n) - sp.A, sp.B[:, 1]) for fk in f]
    assert np.allclose(H, h, rtol=1e-6, atol=1e-9 * np.abs(h).max())


def test_bode_is_the_commands_equivalent_curve(cli_json):
    for path in MODELS:
        b = cli_json("bode", "--json", "--input", "fy", "--output", "rx", "--points", "60", "--leg-mass-ratio", "0.01", *args(path))
        curve = b["curves"][0]
        assert curve["label"] == "equivalent model"
        h = load(path).bode("fy", "rx", b["frequencies_hz"])
        assert np.allclose(np.abs(h), curve["magnitude"], rtol=1e-12, atol=0)
        phase = np.degrees(np.angle(h))
        phase[phase <= -180] += 360  # the command's phase lies in (-180, 180]
        assert np.allclose(phase, curve["phase_deg"], rtol=0, atol=1e-9)


def test_static_limit_is_the_compliance():
    # H(0) = e_out^T K^-1 e_in: the closed form at zero frequency.
    m = hexaflex.Model.from_file("examples/gough66.toml")
    K = m.analyze().stiffness
    h = m.bode("fx", "ry", [0.0])
    assert np.isclose(h[0].real, np.linalg.inv(K)[4, 0], rtol=1e-10) and h[0].imag == 0


@pytest.mark.parametrize("path", MODELS)
def test_two_port_is_the_commands(cli_json, path):
    t = load(path).two_port()
    e = cli_json("export", "--two-port", "--format", "json", *args(path))
    assert np.array_equal(t.stiffness, np.array(e["stiffness"], dtype=float).reshape(12, 12))
    assert t.dofs == e["dofs"]
    assert t.base_reference_point == e["base_reference_point"]
    t2 = load(path).two_port(base_point=[0.0, 0.0, -0.3])
    e2 = cli_json("export", "--two-port", "--format", "json", "--base-point", "0,0,-0.3", *args(path))
    assert np.array_equal(t2.stiffness, np.array(e2["stiffness"], dtype=float).reshape(12, 12))
    # Symmetric, and a rigid motion of both ports together costs no force: the twist (v, w) at
    # the platform's point o is (v + w x (o_B - o), w) at the base's point o_B.
    K = t.stiffness
    assert np.allclose(K, K.T, rtol=0, atol=1e-12 * np.abs(K).max())
    r = np.array(t.base_reference_point) - np.array(t.platform_reference_point)
    for k in range(6):
        x = np.zeros(6)
        x[k] = 1.0
        v, w = x[:3], x[3:]
        rigid = np.concatenate([x, v + np.cross(w, r), w])
        assert np.allclose(K @ rigid, 0, rtol=0, atol=1e-9 * np.abs(K).max())
