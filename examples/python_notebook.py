# %% [markdown]
# # hexaflex in a notebook
#
# A plain Python file in notebook cells (`# %%`): it runs top to bottom with
# `python3 examples/python_notebook.py`, or cell by cell in Jupyter or VS Code. It needs the
# package (`python3 -m pip install ./crates/hexaflex-py`), and matplotlib, python-control and
# SciPy for the last cells. Figures go to the directory in `$HEXAFLEX_FIGURES` (default: a
# temporary directory), printed at the end.
#
# Units are SI (m, rad, kg, s, N); DOF order x, y, z, rx, ry, rz at the model's reference point.

# %%
import os
import tempfile
from pathlib import Path

import numpy as np

import hexaflex

HERE = Path(__file__).resolve().parent
FIGURES = Path(os.environ.get("HEXAFLEX_FIGURES") or tempfile.mkdtemp(prefix="hexaflex-"))
FIGURES.mkdir(parents=True, exist_ok=True)

# %% [markdown]
# ## Load: the paper's case, and a 6-6 hexapod from its file

# %%
paper = hexaflex.Model.paper_case()
bench = hexaflex.Model.from_file(HERE / "gough66.toml")
print(paper, bench, sep="\n")
print("warnings:", bench.warnings or "none")
print("a few keys:", bench.keys()[:4], "...")

# %% [markdown]
# ## Analyse: K, M and the modes as NumPy arrays

# %%
analysis = bench.analyze()
K, M, Phi = analysis.stiffness, analysis.mass_matrix, analysis.mode_shapes
print("natural frequencies (Hz):", np.round(analysis.frequencies_hz, 3))
print("Phi^T M Phi = I:", np.allclose(Phi.T @ M @ Phi, np.eye(6)))
# The same numbers `hexaflex analyze --json` prints:
summary = analysis.to_dict()
print("units of K:", summary["units"]["stiffness"])

# %% [markdown]
# ## A parameter study: softer legs

# %%
k0 = bench.value("legs.stiffness")
factors = np.linspace(0.5, 1.5, 11)
first = [bench.with_values({"legs.stiffness": s * k0}).analyze().frequencies_hz[0] for s in factors]
# Axial legs: K is proportional to the leg stiffness, so f scales with its square root.
assert np.allclose(first, first[5] * np.sqrt(factors))

# %% [markdown]
# ## Plot with matplotlib: the frequency response from fx to x

# %%
import matplotlib

matplotlib.use("Agg")  # files only; drop this line in Jupyter
import matplotlib.pyplot as plt

f = np.geomspace(10, 1000, 800)
fig, (ax_mag, ax_phase) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
for model, label in [(paper, "paper's case"), (bench, "6-6 bench mount")]:
    h = model.bode("fx", "x", f)
    ax_mag.loglog(f, np.abs(h), label=label)
    ax_phase.semilogx(f, np.degrees(np.angle(h)))
ax_mag.set_ylabel("|H| (m/N)")
ax_phase.set_ylabel("phase (deg)")
ax_phase.set_xlabel("frequency (Hz)")
ax_mag.legend()
fig.savefig(FIGURES / "bode_fx_x.png", dpi=120)

fig, ax = plt.subplots(figsize=(7, 3))
ax.plot(factors, first, "o-")
ax.set_xlabel("leg stiffness / nominal")
ax.set_ylabel("first frequency (Hz)")
fig.savefig(FIGURES / "first_frequency.png", dpi=120)

# %% [markdown]
# ## Export to python-control and SciPy

# %%
import control

ss = bench.state_space(inputs=["fx", "tz"], outputs=["x", "rz"])
sys = ss.to_control()
print(sys.input_labels, sys.output_labels, ss.A.shape, ss.realization)
H = control.frequency_response(sys, 2 * np.pi * f).complex  # outputs x inputs x frequencies
assert np.allclose(H[0, 0], bench.bode("fx", "x", f), rtol=1e-6)
print("poles (Hz):", np.round(np.sort(np.abs(control.poles(sys)))[::2] / (2 * np.pi), 3))
scipy_sys = ss.to_scipy()

# %% [markdown]
# ## Monte Carlo over the paper's tolerances

# %%
mc = paper.montecarlo(20000, seed=1)
print("mode 1: mean %.3f Hz, std %.3f Hz" % (mc.summary["frequencies"][0]["mean_hz"], mc.summary["frequencies"][0]["std_hz"]))
fig, ax = plt.subplots(figsize=(7, 3))
ax.hist(mc.frequencies_hz[:, 0], bins=60)
ax.set_xlabel("first frequency (Hz)")
fig.savefig(FIGURES / "montecarlo_mode1.png", dpi=120)

# %% [markdown]
# ## The reviewer's report

# %%
report = paper.report(FIGURES / "paper-report", force=True)
print(f"{report['index']}: {report['passed']} checks passed, {report['failed']} failed, "
      f"{report['not_applicable']} not applicable, {len(report['figures'])} figures")
assert report["failed"] == 0

print("figures in", FIGURES)
