"""Loading, keys, values and errors, compared with the command."""

import math

import numpy as np
import pytest

import hexaflex
from conftest import EXAMPLES, MODELS, args, load


def test_the_paper_case_built_in_and_from_its_file_are_the_same_model():
    built_in = hexaflex.Model.paper_case()
    from_file = hexaflex.Model.from_file(EXAMPLES / "athena.toml")
    from_text = hexaflex.Model.from_toml((EXAMPLES / "athena.toml").read_text())
    assert built_in.source == "built-in (examples/athena.toml)"
    assert from_text.source == "model text"
    assert built_in.name == from_file.name == from_text.name
    f = [m.analyze().frequencies_hz for m in (built_in, from_file, from_text)]
    assert np.array_equal(f[0], f[1]) and np.array_equal(f[0], f[2])
    # The paper's printed first frequency (Table A2), to its printed digits.
    assert abs(f[0][0] - 120.2847) < 1e-3


def test_keys_and_values_are_the_sweep_keys():
    m = hexaflex.Model.paper_case()
    keys = m.keys()
    assert "legs.youngs_modulus" in keys and "platform.mass" in keys
    assert m.value("legs.youngs_modulus") == 70e9
    assert hexaflex.Model.unit("platform.mass") == "kg"


def test_with_values_returns_a_new_model_whose_frequencies_follow_the_closed_form():
    # Axial legs: K is proportional to E, so every frequency scales with sqrt(E).
    m = hexaflex.Model.paper_case()
    stiffer = m.with_values({"legs.youngs_modulus": 4 * 70e9})
    assert m.value("legs.youngs_modulus") == 70e9  # unchanged
    f0, f1 = m.analyze().frequencies_hz, stiffer.analyze().frequencies_hz
    assert np.allclose(f1, 2 * f0, rtol=1e-12, atol=0)
    # A 6-6 model with K and M both four times larger has the same frequencies.
    g = hexaflex.Model.from_file("examples/gough66.toml")
    scaled = g.with_values(
        {
            "legs.stiffness": 4 * g.value("legs.stiffness"),
            "platform.mass": 4 * g.value("platform.mass"),
            **{f"platform.inertia[{i}][{i}]": 4 * g.value(f"platform.inertia[{i}][{i}]") for i in range(3)},
        }
    )
    assert np.allclose(scaled.analyze().frequencies_hz, g.analyze().frequencies_hz, rtol=1e-12)


def test_warnings_are_the_commands(cli):
    for path in ["examples/athena.toml", "examples/gough66.toml", "examples/as_built_asymmetric.toml"]:
        code, _, err = cli("analyze", path)
        assert code == 0
        expected = [l[len(f"warning: {path}: "):] for l in err.splitlines() if l.startswith("warning: ")]
        assert hexaflex.Model.from_file(path).warnings == expected


@pytest.mark.parametrize(
    "text, needle",
    [
        ("name = 'x'\n[geometry\n", "line 2"),
        ((EXAMPLES / "athena.toml").read_text().replace("mass = 10.0", "mass = -10.0"), "line 19: platform.mass"),
        ((EXAMPLES / "athena.toml").read_text().replace("mass = 10.0", "mas = 10.0"), "mas"),
    ],
)
def test_bad_text_raises_model_error_with_the_commands_message(cli, tmp_path, text, needle):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    code, out, err = cli("analyze", str(path))
    assert code != 0 and out == ""
    with pytest.raises(hexaflex.ModelError) as e:
        hexaflex.Model.from_file(path)
    assert needle in str(e.value)
    assert err.strip() == f"error: {e.value}"
    assert isinstance(e.value, ValueError)
    with pytest.raises(hexaflex.ModelError, match="^model text: "):
        hexaflex.Model.from_toml(text)


def test_a_missing_file_and_a_directory_raise_model_error(cli):
    for path in ["no/such/model.toml", "examples"]:
        code, _, err = cli("analyze", path)
        with pytest.raises(hexaflex.ModelError) as e:
            hexaflex.Model.from_file(path)
        assert code != 0 and err.strip() == f"error: {e.value}"


def test_bad_values_and_options_raise_model_error():
    m = hexaflex.Model.paper_case()
    with pytest.raises(hexaflex.ModelError, match="unknown parameter `legs.youngs`"):
        m.with_values({"legs.youngs": 1.0})
    with pytest.raises(hexaflex.ModelError, match="platform.mass"):
        m.with_values({"platform.mass": -1.0})
    with pytest.raises(hexaflex.ModelError, match="platform.mass"):
        m.with_values({"platform.mass": math.nan})
    with pytest.raises(hexaflex.ModelError, match="impulse"):
        m.analyze(impulse=-1.0)
    with pytest.raises(hexaflex.ModelError, match="unknown input `fq`"):
        m.state_space(inputs=["fq"])
    with pytest.raises(hexaflex.ModelError, match="realization"):
        m.state_space(realization="balanced")
    with pytest.raises(hexaflex.ModelError, match="unknown input `fq`"):
        m.bode("fq", "x", [10.0])
    with pytest.raises(hexaflex.ModelError, match="`q` is not a DOF"):
        m.bode("fx", "q", [10.0])
    with pytest.raises(hexaflex.ModelError):
        m.montecarlo(0)


def test_a_relative_modal_summary_is_read_next_to_the_model(cli_json):
    path = "examples/athena_modal_summary.toml"
    m = hexaflex.Model.from_file(path)
    assert m.analyze().to_dict() == cli_json("analyze", "--json", path)
    # The same text given alone cannot find its file, unless told the directory.
    with pytest.raises(hexaflex.ModelError):
        hexaflex.Model.from_toml(m.text, directory="/")
    assert hexaflex.Model.from_toml(m.text, directory=EXAMPLES).name == m.name
