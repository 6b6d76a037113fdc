"""hexaflex: flexible hexapod (Stewart platform) models from Python.

Load a model, analyse it, and get NumPy arrays and python-control objects::

    import hexaflex
    model = hexaflex.Model.from_file("examples/gough66.toml")
    analysis = model.analyze()
    analysis.frequencies_hz          # natural frequencies (Hz)
    sys = model.state_space().to_control()

Units are SI throughout (m, rad, kg, s, N); the DOF order is x, y, z, rx, ry, rz (twists at
the model's reference point, platform frame). Every dict a method returns equals the JSON
object the ``hexaflex`` command prints for the same options. Errors raise
:class:`ModelError` (a ``ValueError``) with the command's message.
"""

from ._hexaflex import (
    Analysis,
    Model,
    ModelError,
    MonteCarloResult,
    StateSpace,
    TwoPort,
    __version__,
)

__all__ = [
    "Analysis",
    "Model",
    "ModelError",
    "MonteCarloResult",
    "StateSpace",
    "TwoPort",
    "__version__",
]
