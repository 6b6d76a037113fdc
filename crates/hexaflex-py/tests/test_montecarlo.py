"""`Model.montecarlo()`: the command's summary for the same seed, and the samples behind it."""

import numpy as np
import pytest

import hexaflex
from conftest import MODELS, args, load


@pytest.mark.parametrize("path", MODELS + ["examples/as_built_asymmetric.toml"])
def test_summary_is_the_commands_json(cli_json, path):
    r = load(path).montecarlo(3000, seed=7, threads=2)
    e = cli_json("montecarlo", "--json", "--samples", "3000", "--seed", "7", "--threads", "2", *args(path))
    assert r.summary == e
    f = r.frequencies_hz
    assert f.shape == (3000, 6)
    ok = ~np.isnan(f).any(axis=1)
    assert ok.sum() == 3000 - e["failed_samples"]
    for s, column in zip(e["frequencies"], f[ok].T):
        assert s["min_hz"] == column.min() and s["max_hz"] == column.max()
        assert np.isclose(s["mean_hz"], column.mean(), rtol=1e-12)
        assert np.isclose(s["std_hz"], column.std(ddof=1), rtol=1e-9)


def test_threads_do_not_change_the_samples():
    m = hexaflex.Model.paper_case()
    a, b = m.montecarlo(2000, seed=3, threads=1), m.montecarlo(2000, seed=3, threads=2)
    assert np.array_equal(a.frequencies_hz, b.frequencies_hz, equal_nan=True)
    a.summary.pop("threads"), b.summary.pop("threads")
    assert a.summary == b.summary


def test_percentiles_are_the_commands(cli_json):
    r = hexaflex.Model.paper_case().montecarlo(1000, seed=1, threads=1, percentiles=[10, 50, 99.5])
    e = cli_json("montecarlo", "--json", "-n", "1000", "--seed", "1", "--threads", "1", "--percentiles", "10,50,99.5")
    assert r.summary == e


def test_a_free_base_samples_the_whole_models_flexible_modes(cli_json):
    # The spacecraft (free base, two solar arrays): one column per flexible mode of the whole
    # model, the command's summary, and the nominal frequencies analyze gives.
    path = "examples/spacecraft.toml"
    r = load(path).montecarlo(200, seed=2, threads=2)
    e = cli_json("montecarlo", "--json", "--samples", "200", "--seed", "2", "--threads", "2", path)
    assert r.summary == e
    n = len(cli_json("analyze", "--json", path)["frequencies_hz"])
    assert n > 6 and r.frequencies_hz.shape == (200, n)
    assert len(e["frequencies"]) == n
