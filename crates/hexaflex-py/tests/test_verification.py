"""verify and validate: the commands' JSON for the same options, and the analysis' modes."""

import numpy as np
import pytest

import hexaflex
from conftest import MODELS, args, load


@pytest.mark.parametrize("path", MODELS)
def test_verify_is_the_commands_and_finds_the_analysis_modes(cli_json, path):
    m = load(path)
    d = m.verify(input="fx")
    assert d == cli_json("verify", "--json", "--input", "fx", *args(path))
    assert d["pass"] and d["checks"] == d["passed"] > 0
    # The analytic terms are the eigen-solver's modes; the simulation found them.
    f = m.analyze().frequencies_hz
    assert np.allclose(d["frequencies_hz"], f, rtol=1e-12)
    for case in d["cases"]:
        for out in case["outputs"]:
            for t in out["terms"]:
                if t["checked"] and t["kind"] == "primary":
                    assert np.min(np.abs(f - t["expected_frequency_hz"])) < 1e-9 * f[-1]
                    assert abs(t["identified_frequency_hz"] / t["expected_frequency_hz"] - 1) < 1e-5


def test_verify_options_are_the_commands(cli_json):
    m = hexaflex.Model.paper_case()
    opts = dict(input="tz", integrator="exact", dt=2e-5, duration=0.4, impulse=0.02)
    d = m.verify(**opts)
    assert d == cli_json(
        "verify", "--json", "--input", "tz", "--integrator", "exact", "--dt", "2e-5",
        "--duration", "0.4", "--impulse", "0.02",
    )
    assert d["integrator"] == "exact" and d["step_s"] == 2e-5 and d["impulse"] == 0.02


@pytest.mark.parametrize("path", MODELS)
def test_validate_is_the_commands(cli_json, path):
    m = load(path)
    # Fast options (the debug-built command takes ~10 s CPU with them, minutes at the defaults).
    d = m.validate(input="fz", leg_mass_ratio=[1e-3], steps_per_period=50.0, duration=0.05)
    assert d == cli_json(
        "validate", "--json", "--input", "fz", "--leg-mass-ratio", "1e-3",
        "--steps-per-period", "50", "--duration", "0.05", *args(path),
    )
    assert d["pass"]
    # The linearised multibody model has the equivalent model's frequencies.
    lin = d["linearization"]
    assert np.allclose(lin["equivalent_frequencies_hz"], m.analyze().frequencies_hz, rtol=1e-12)
    assert np.allclose(lin["frequencies_hz"], lin["equivalent_frequencies_hz"], rtol=1e-5)


def test_bad_verification_options_raise_model_error():
    m = hexaflex.Model.paper_case()
    cases = [
        (dict(dt=-1.0), "--dt: must be a positive finite number"),
        (dict(duration=float("nan")), "--duration"),
        (dict(steps_per_period=0.0), "--steps-per-period"),
        (dict(dt=1e-5, steps_per_period=50.0), "--dt: cannot be used with --steps-per-period"),
        (dict(impulse=0.0), "--impulse"),
        (dict(amplitude_tolerance=-1.0), "--amplitude-tolerance"),
        (dict(input="fq"), "--input: unknown input `fq`"),
        (dict(integrator="euler"), "integrator"),
        (dict(convergence=True, dt=1e-5), "--convergence: cannot be used with --dt"),
        (dict(history="no/such/file.csv"), "history file"),
    ]
    for kwargs, message in cases:
        with pytest.raises(hexaflex.ModelError, match=message):
            m.verify(**kwargs)
    for kwargs, message in [
        (dict(input="x"), "--input: unknown input `x`"),
        (dict(leg_mass_ratio=[2.0]), "--leg-mass-ratio: 2"),
        (dict(tolerance=0.0), "--tolerance"),
        (dict(dt=1e-5, steps_per_period=50.0), "--dt: cannot be used"),
    ]:
        with pytest.raises(hexaflex.ModelError, match=message):
            m.validate(**kwargs)


def test_a_refused_option_has_the_commands_message(cli):
    code, _, err = cli("verify", "--input", "fq")
    assert code != 0
    with pytest.raises(hexaflex.ModelError) as e:
        hexaflex.Model.paper_case().verify(input="fq")
    assert str(e.value) in err


def test_a_non_finite_result_raises_model_error_naming_it_as_the_command_does(cli):
    # An impulse of 1e200 N s: the identification's residual (a root mean square) overflows.
    code, out, err = cli("verify", "--json", "--input", "fx", "--impulse", "1e200")
    assert code != 0 and out == ""
    assert "`cases[0].outputs[0].residual_rms` is inf" in err
    with pytest.raises(hexaflex.ModelError, match=r"not a finite number: `cases\[0\]\.outputs\[0\]\.residual_rms` is inf"):
        hexaflex.Model.paper_case().verify(input="fx", impulse=1e200)
