"""Validates a hexaflex FMU with FMPy and simulates it, Model Exchange (FMPy's CVode) and
Co-Simulation, under a step and an impulse on one input, against the exact response of the
exported state space computed here with SciPy's matrix exponential: s(t) = Gamma(t) U for the
step U, [[Phi, Gamma], [0, I]] = expm([[A, B], [0, 0]] t) (Van Loan); for the impulse J, the
state jumps to B J at t = 0+ and then moves freely, s(t) = expm(A t) B J, which FMPy is given
as the states' start values.

Usage: python3 fmu_check.py MODEL.fmu EXPORT.json INPUT_INDEX

Prints one JSON object: FMPy's validation problems, the variables, and for each interface and
input the worst error relative to each output's peak.
"""

import json
import sys

import numpy as np
import scipy.linalg

import fmpy
from fmpy.validation import validate_fmu


def main():
    fmu_path, json_path, j = sys.argv[1], sys.argv[2], int(sys.argv[3])
    problems = list(validate_fmu(fmu_path))
    md = fmpy.read_model_description(fmu_path, validate=True)
    d = json.load(open(json_path))
    a, b, c, dd = (np.array(d[k], dtype=float) for k in "ABCD")
    n = a.shape[0]
    inputs = [v.name for v in md.modelVariables if v.causality == "input"]
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    units = {v.name: v.unit for v in md.modelVariables}
    # The slowest oscillation sets the duration, the fastest the output interval.
    w = np.abs(np.linalg.eigvals(a).imag)
    w_min = w[w > 1e-6 * w.max()].min()
    period = 2 * np.pi / w_min
    t_end = 2.0 * period
    dt = period / 400

    def step_states(t):
        m = b.shape[1]
        big = np.zeros((n + m, n + m))
        big[:n, :n] = a
        big[:n, n:] = b
        e = scipy.linalg.expm(big * t)
        return e[:n, n:]

    # The amplitude that makes the step's largest output about 1.
    probe = np.array([c @ step_states(t)[:, j] for t in np.linspace(0, t_end, 50)])
    amplitude = 1.0 / np.abs(probe).max()

    # The impulse that makes the free response's largest output about 1.
    free = np.array([c @ scipy.linalg.expm(a * t) @ b[:, j] for t in np.linspace(0, t_end, 50)])
    impulse = 1.0 / np.abs(free).max()

    def reference(times, kind):
        out = []
        for t in times:
            if kind == "step":
                out.append(c @ step_states(t)[:, j] * amplitude + dd[:, j] * amplitude)
            else:
                out.append(c @ scipy.linalg.expm(a * t) @ b[:, j] * impulse)
        return np.array(out)

    states = [v.name for v in md.modelVariables if v.name.startswith("state.")]

    result = {"problems": problems, "inputs": inputs, "outputs": outputs, "units": units, "errors": {}}
    for fmi_type in ["ModelExchange", "CoSimulation"]:
        for kind in ["step", "impulse"]:
            dtype = [("time", np.float64)] + [(name, np.float64) for name in inputs]
            u = [amplitude if (kind == "step" and k == j) else 0.0 for k in range(len(inputs))]
            signal = np.array([(0.0, *u), (t_end, *u)], dtype=dtype)
            start = {} if kind == "step" else dict(zip(states, (b[:, j] * impulse).tolist()))
            res = fmpy.simulate_fmu(
                fmu_path,
                fmi_type=fmi_type,
                start_time=0.0,
                stop_time=t_end,
                output_interval=dt,
                relative_tolerance=1e-11,
                input=signal,
                start_values=start,
                output=outputs,
            )
            times = res["time"]
            got = np.array([res[name] for name in outputs]).T
            ref = reference(times, kind)
            peaks = np.abs(ref).max(axis=0)
            scale = np.where(peaks < 1e-9 * peaks.max(), peaks.max(), peaks)
            err = (np.abs(got - ref).max(axis=0) / scale).max()
            key = f"{fmi_type} {kind}"
            result["errors"][key] = float(err)
            result.setdefault("samples", {})[key] = int(len(times))
    print(json.dumps(result))


main()
