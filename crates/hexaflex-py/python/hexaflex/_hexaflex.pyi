"""Type stubs of the Rust extension ``hexaflex._hexaflex`` (re-exported by ``hexaflex``).

Units are SI (m, rad, kg, s, N); DOF order x, y, z, rx, ry, rz: twists at the model's
reference point in the platform frame, wrenches fx, fy, fz, tx, ty, tz at the same point.
"""

from os import PathLike
from typing import Any, Mapping, Sequence

import numpy as np
import numpy.typing as npt

__version__: str

class ModelError(ValueError):
    """A model or option the library refuses: the message names the key (and line) and the
    problem, as the ``hexaflex`` command says it."""

class Model:
    """A validated hexapod model (TOML model file, TOML text or the paper's case)."""

    @staticmethod
    def from_file(path: str | PathLike[str]) -> Model:
        """Loads a TOML model file; files it refers to are read relative to it."""
    @staticmethod
    def from_toml(text: str, directory: str | PathLike[str] | None = None) -> Model:
        """Validates TOML text; files it refers to are read relative to ``directory``
        (default: the working directory)."""
    @staticmethod
    def paper_case() -> Model:
        """The paper's case study (Table A1, ``examples/athena.toml``), built in."""
    def with_values(self, values: Mapping[str, float]) -> Model:
        """A new model with numeric keys changed (dotted keys as ``hexaflex sweep --param``
        takes them, e.g. ``{"legs.youngs_modulus": 60e9}``), validated again."""
    def keys(self) -> list[str]:
        """The numeric keys ``with_values`` takes, in the file's order."""
    def value(self, key: str) -> float:
        """The value of one numeric key (SI units: see ``Model.unit``)."""
    @staticmethod
    def unit(key: str) -> str:
        """The SI unit of a numeric key (``""`` when dimensionless)."""
    @property
    def warnings(self) -> list[str]:
        """The validation's warnings, each ``key: message``."""
    @property
    def name(self) -> str:
        """The model's name."""
    @property
    def source(self) -> str:
        """Its path, ``built-in (examples/athena.toml)`` or ``model text``."""
    @property
    def physics(self) -> list[str]:
        """What the linear model includes (``axial legs``, ``leg bending``, ...)."""
    @property
    def text(self) -> str:
        """The TOML text it was loaded from."""
    def with_massless_legs(self) -> Model:
        """The same model with massless struts (the paper's equivalent model)."""
    def analyze(self, impulse: float = 0.01, massless_legs: bool = False) -> Analysis:
        """K, M, C, the modes and the Table A2 impulse responses (impulse in N s or N m s).
        Releases the GIL; Ctrl-C interrupts it."""
    def state_space(
        self,
        inputs: Sequence[str] | None = None,
        outputs: Sequence[str] | None = None,
        realization: str = "auto",
    ) -> StateSpace:
        """(A, B, C, D) as ``hexaflex export``: inputs fx..tz, base_fx..base_tz, leg1..leg6
        (default: the platform wrench); outputs DOF names, leg1..leg6, each with ``_dot``
        (default: the platform DOFs); realization ``auto``, ``physical`` or ``modal``."""
    def two_port(self, base_point: Sequence[float] | None = None) -> TwoPort:
        """The 12x12 two-port stiffness; the base port at ``base_point`` (m, platform frame;
        default: the centroid of the base attachment points)."""
    def bode(
        self, input: str, output: str, frequencies_hz: Sequence[float] | npt.ArrayLike
    ) -> npt.NDArray[np.complex128]:
        """H(j 2 pi f) from ``input`` (fx..tz) to the DOF ``output`` (x..rz) at each frequency
        (Hz): m/N, rad/N, m/(N m) or rad/(N m)."""
    def montecarlo(
        self,
        samples: int,
        seed: int = 0,
        threads: int | None = None,
        percentiles: Sequence[float] | None = None,
        massless_legs: bool = False,
    ) -> MonteCarloResult:
        """Monte Carlo over the model's ``[tolerances]`` (``hexaflex montecarlo``): the six
        frequencies of a fixed base, the whole model's flexible ones on a free base; at most
        6e8 frequencies (1e8 samples of six). Releases the GIL; Ctrl-C stops it."""

    def pose(
        self,
        translation: Sequence[float] = (0.0, 0.0, 0.0),
        rotation_deg: Sequence[float] = (0.0, 0.0, 0.0),
        massless_legs: bool = False,
    ) -> dict[str, Any]:
        """``hexaflex pose --json``: the reference point displaced by ``translation`` (m) and
        rotated by the rotation vector ``rotation_deg`` (deg) about it."""
    def check(self, massless_legs: bool = False) -> dict[str, Any]:
        """``hexaflex check --json``: the ``[requirements]`` with margins; ``passed``."""
    def sweep(self, params: Sequence[str]) -> dict[str, Any]:
        """``hexaflex sweep --json``: each param an axis ``key=start:stop:count``. Releases
        the GIL; Ctrl-C stops it."""
    def sensitivity(self, check: bool = False, tolerance: float = 1e-6) -> dict[str, Any]:
        """``hexaflex sensitivity --json [--check --tolerance T]``: (p / f) df/dp of every
        frequency to every numeric key. Releases the GIL; Ctrl-C interrupts it."""
    def verify(
        self,
        input: str | None = None,
        integrator: str | None = None,
        steps_per_period: float | None = None,
        dt: float | None = None,
        duration: float | None = None,
        impulse: float | None = None,
        amplitude_tolerance: float | None = None,
        frequency_tolerance: float | None = None,
        decay_rate_tolerance: float | None = None,
        convergence: bool = False,
        history: str | PathLike[str] | None = None,
    ) -> dict[str, Any]:
        """``hexaflex verify --json`` with the same options (the paper's Section 4.3): each
        Table A2 impulse (``impulse``: N s or N m s, default 0.01; ``input``: one case, fx..tz)
        integrated (``integrator``: rk4, exact or newmark; ``steps_per_period`` of the highest
        mode, default 100, or ``dt`` in s; ``duration`` in s, default 20 periods of the
        slowest mode), identified blind and compared with the analytic terms at the relative
        tolerances (amplitude and frequency 1e-5, decay rate 1e-4). ``convergence=True``:
        ``verify --convergence``; ``history``: ``verify --history FILE`` (a wrench history
        CSV). A failed check does not raise (see ``["pass"]``). Releases the GIL; Ctrl-C
        stops it."""
    def validate(
        self,
        input: str | None = None,
        impulse: float | None = None,
        tolerance: float | None = None,
        leg_mass_ratio: Sequence[float] | None = None,
        steps_per_period: float | None = None,
        dt: float | None = None,
        duration: float | None = None,
        amplitude_sweep: bool = False,
        sweep_tolerance: float | None = None,
    ) -> dict[str, Any]:
        """``hexaflex validate --json`` with the same options (the paper's Section 4.4): the
        equivalent model against the nonlinear multibody hexapod; each Table A2 impulse
        (``impulse``: N s or N m s; ``input``: one case, fx..tz) at ``steps_per_period`` of
        the highest mode (default 200) or ``dt`` (s) over ``duration`` (s), checked at the
        relative ``tolerance`` (default 0.1, the paper's); the strut-mass study at each
        ``leg_mass_ratio`` (strut mass over platform mass, in (0, 1]; default 1e-4, 1e-3,
        1e-2); ``amplitude_sweep``: where linearity ends (relative drift
        ``sweep_tolerance``, default 1e-3). A failed check does not raise (see ``["pass"]``).
        Releases the GIL; Ctrl-C stops it."""

    def report(
        self,
        out_dir: str | PathLike[str],
        force: bool = False,
        impulse: float = 0.01,
        figures: str | PathLike[str] | None = None,
    ) -> dict[str, Any]:
        """``hexaflex report --out OUT_DIR`` with the same options: the whole study as one
        self-contained HTML page, ``out_dir/index.html``, with its SVG figures in
        ``out_dir/figures/``. ``out_dir`` must not exist (its parent must), or be empty, or
        ``force=True`` given (then only the report's own files there are replaced, all
        together). ``figures``: also write every figure as ``NAME.svg`` into that existing
        directory. ``impulse``: of each Table A2 case (N s, N m s). Returns ``index`` (the
        page's path), ``figures`` (file names), ``passed``, ``failed``, ``not_applicable``
        and ``checks`` (each: ``section``, ``name``, ``outcome`` "pass", "fail" or "not
        applicable", ``value``, ``relation`` "<=" or ">", ``threshold``, and ``reason`` where
        it does not apply). A failed check does not raise. Releases the GIL; Ctrl-C stops it
        and writes nothing."""

class Analysis:
    """The modal analysis of a model (``Model.analyze()``)."""

    @property
    def stiffness(self) -> npt.NDArray[np.float64]:
        """K (6x6): N/m, N/rad and N m/m, N m/rad by block."""
    @property
    def mass_matrix(self) -> npt.NDArray[np.float64]:
        """M (6x6): kg, kg m, kg m^2 by block."""
    @property
    def damping_matrix(self) -> npt.NDArray[np.float64] | None:
        """C (6x6; N s/m, N s/rad, N m s/rad), None when the model is undamped."""
    @property
    def frequencies_hz(self) -> npt.NDArray[np.float64]:
        """The natural frequencies (Hz), ascending: with a free base, the whole model's flexible
        modes (to_dict()["held_base"] has the hexapod's with its base held)."""
    @property
    def mode_shapes(self) -> npt.NDArray[np.float64]:
        """Phi (DOFs x modes), column j mode j in the order of to_dict()["dofs"] (6 for a fixed
        base), mass-normalised: Phi.T @ M @ Phi = I."""
    def to_dict(self) -> dict[str, Any]:
        """The analysis as ``hexaflex analyze --json`` prints it (mode_shapes there: one list
        per mode)."""

class StateSpace:
    """A state-space model with named states, inputs and outputs (SI units)."""

    @property
    def A(self) -> npt.NDArray[np.float64]: ...
    @property
    def B(self) -> npt.NDArray[np.float64]: ...
    @property
    def C(self) -> npt.NDArray[np.float64]: ...
    @property
    def D(self) -> npt.NDArray[np.float64]: ...
    @property
    def input_names(self) -> list[str]: ...
    @property
    def output_names(self) -> list[str]: ...
    @property
    def state_names(self) -> list[str]: ...
    @property
    def input_units(self) -> list[str]: ...
    @property
    def output_units(self) -> list[str]: ...
    @property
    def state_units(self) -> list[str]: ...
    @property
    def realization(self) -> str:
        """``modal`` or ``physical``."""
    def to_control(self) -> Any:
        """A python-control ``StateSpace`` with the names."""
    def to_scipy(self) -> Any:
        """A ``scipy.signal.StateSpace`` (continuous time)."""

class TwoPort:
    """The hexapod's 12x12 two-port stiffness (``Model.two_port()``)."""

    @property
    def stiffness(self) -> npt.NDArray[np.float64]:
        """K (12x12; N/m, N/rad, N m/m, N m/rad by block), DOFs [x_P; x_B]."""
    @property
    def dofs(self) -> list[str]: ...
    @property
    def platform_reference_point(self) -> list[float]:
        """m, platform frame."""
    @property
    def base_reference_point(self) -> list[float]:
        """m, platform frame."""

class MonteCarloResult:
    """A Monte Carlo run (``Model.montecarlo()``)."""

    frequencies_hz: npt.NDArray[np.float64]
    """Every sample's frequencies (Hz), samples x modes, NaN where a sample failed."""
    summary: dict[str, Any]
    """``hexaflex montecarlo --json``'s object for the same seed, threads and percentiles."""
