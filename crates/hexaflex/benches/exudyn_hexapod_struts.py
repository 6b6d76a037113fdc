"""Exudyn on the same hexapod with strut bodies as the `multibody_step` benchmark ("one step,
strut bodies 1%"), built as a constrained multibody model and integrated by Exudyn's implicit
generalised-alpha: a side-by-side measurement of the cost per step, and a check of hexaflex's
strut-body model by a tool nobody here wrote.

Mechanism (crates/hexaflex/src/multibody/strut.rs): a rigid platform (mass m_P, inertia I_c
about its centre of mass c) on six UPS legs, a fixed base, no gravity. Leg i joins its base point
B_i to its platform point P_i (length l_i, unit u_i, leg frame [x y z] with z = u_i and
y = (e_z x u_i)/|e_z x u_i|, `geometry::leg_frame`); its two bodies are joined by

* a universal joint at B_i between the ground and the lower body: the first pin a = y fixed in
  the ground, the cross pin x fixed in the lower body (Exudyn GenericJoint with constrained axes
  [1,1,1,1,0,0], whose one rotation equation t_y0 . t_z1 = 0 keeps the pins perpendicular);
* a prismatic joint between the lower and the upper body along the leg (GenericJoint
  [1,1,0,1,1,1], free along the leg frame's z);
* a spherical joint at P_i between the upper body and the platform (SphericalJoint);
* the leg's spring-damper between the lower body at B_i and the upper body at P_i (SpringDamper:
  their distance is the leg length, their line the prismatic axis), f = k (L - l) + c dL/dt
  with k and c the analysis's `leg_physics` (k = E A / l for the paper's legs, c = 0); models
  with other physics (preload, gravity, joint or bending stiffness, modal damping, a free base)
  are refused with the physics named.

The platform is 6 DOF; each leg's U-P-S chain has none of its own (its spin about the leg is the
universal joint's). Strut mass, the default mass model (`with_leg_mass_ratio`, `[legs.strut]
mass` or `mass_ratio`): each strut of mass m_s is two uniform slender rods of m_s/2 and half the
leg length, the lower hinged at B_i (centre of mass l/4 up the leg), the upper hanging from P_i
(centre of mass l/4 below it), each of inertia m_s l^2/96 across the leg about its centre of mass
and none about it. Initial condition: at equilibrium, the platform twist at the reference point
nu = M^-1 J after the impulse J (0.01 N s, N m s in every direction as the benchmark, or one
direction with --input), M the small-motion mass matrix with the struts computed here from the
bodies' kinetic energy (the script stops unless it equals the `mass_matrix` of `hexaflex analyze
--json` to 1e-9: the same platform and strut mass), every strut body started with the velocity
its joints impose.

Integrator: `SolveDynamic`'s default, generalised-alpha (index 3, spectral radius 0.9,
Euler-parameter nodes, modified Newton), at a fixed step (adaptive step off), with Exudyn's
EigenSparse linear solver (faster here than its default EXUdense, `--dense`) and Newton's
absolute tolerance raised from 1e-10 N to ten times the residual's round-off floor,
k |r| eps (3e-8 N for the paper's legs; at 1e-10 Newton stalls on a one-direction impulse).
The step defaults to the benchmark's, 200 steps per period of the massless model's highest mode
(399.7358 Hz); `--steps-per-period N` (of that frequency) or `--dt` changes it.

    printf '\\n[legs.strut]\\nmass_ratio = 0.01\\n' | cat examples/athena.toml - > struts.toml
    hexaflex analyze -q --json struts.toml > struts.json
    python3 crates/hexaflex/benches/exudyn_hexapod_struts.py struts.json --model struts.toml

(without --model: the paper's platform, 10 kg, diag(5.62, 5.62, 11.25) kg m^2 at the reference
point, and struts of --mass-ratio times it, default 0.01). Prints Exudyn's version, the wall time
of `SolveDynamic` per step (us, best of --repeat runs of --steps steps, no sensors or file
output), the agreement of the mass matrices, the small-motion frequencies of the constrained
model (`ComputeODE2Eigenvalues`, the constraints projected out by Exudyn) beside the analysis's
exact `frequencies_hz` with their largest relative difference, and the platform's displacement at
the end. `--compare FILE` reads a `hexaflex simulate --nonlinear` CSV of the same model, input
and amplitude, whose sample times fall on this run's steps, integrates once more to its last
time with a sensor on the platform at the reference point and prints, for each DOF whose peak
exceeds 1e-9 of the largest, the largest difference of its history over its peak. `--json`
prints the results as one JSON object (Exudyn's own warnings may precede it: it is the last
line).
"""

import argparse
import json
import sys
import time
import tomllib

import numpy as np
import exudyn as exu
from exudyn.itemInterface import SensorBody
from exudyn.utilities import RigidBodyInertia

DOFS = ["x", "y", "z", "rx", "ry", "rz"]
INPUTS = ["fx", "fy", "fz", "tx", "ty", "tz"]
HIGHEST_MASSLESS_HZ = 399.7358


class Platform:
    """The platform: mass (kg), inertia about its centre of mass (kg m^2) and the centre of
    mass from the reference point o (m, platform axes at equilibrium)."""

    def __init__(self, mass, inertia, com):
        self.mass = float(mass)
        self.inertia = np.array(inertia, dtype=float)
        self.com = np.array(com, dtype=float)

    def mass_matrix(self):
        """Its 6x6 mass matrix in the twist [v; w] at o: J^T diag(m, I) J, v_c = v - [c]x w."""
        jac = np.vstack([np.hstack([np.eye(3), -skew(self.com)]),
                         np.hstack([np.zeros((3, 3)), np.eye(3)])])
        inertia = np.zeros((6, 6))
        inertia[:3, :3] = self.mass * np.eye(3)
        inertia[3:, 3:] = self.inertia
        return jac.T @ inertia @ jac


ATHENA = Platform(10.0, np.diag([5.62, 5.62, 11.25]), [0.0, 0.0, 0.0])


def read_model(path):
    """The platform and each strut's mass from a model file's [platform] and [legs.strut]
    (the default mass model, the same for every leg: per-leg masses fail the mass-matrix check),
    or a one-line exit naming what is not supported here (other physics: the analysis's
    `physics` list)."""
    with open(path, "rb") as f:
        model = tomllib.load(f)
    p = model["platform"]
    platform = Platform(p["mass"], p["inertia"], p.get("center_of_mass", [0.0, 0.0, 0.0]))
    strut = model.get("legs", {}).get("strut", {})
    if set(strut) - {"mass", "mass_ratio"}:
        sys.exit(f"{path}: legs.strut: only `mass` or `mass_ratio` (the default mass model)")
    mass = strut.get("mass", strut.get("mass_ratio", 0.0) * platform.mass)
    if not mass > 0.0:
        sys.exit(f"{path}: legs.strut: this script needs strut bodies (mass or mass_ratio > 0)")
    return platform, mass


def skew(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def leg_frame(u):
    """[x y z] with z = u, y = (e_z x u)/|e_z x u| (geometry::leg_frame)."""
    y = np.cross([0.0, 0.0, 1.0], u)
    n = np.linalg.norm(y)
    y = np.array([0.0, 1.0, 0.0]) if n < 1e-12 else y / n
    return np.column_stack([np.cross(y, u), y, u])


class Leg:
    """One leg: its points from o (m), its spring-damper (k N/m, c N s/m, tension positive:
    f = k (L - l) + c dL/dt) and its two rods."""

    def __init__(self, base, platform, strut_mass, stiffness, damping):
        self.base = base
        self.platform = platform
        self.stiffness = float(stiffness)
        self.damping = float(damping)
        d = platform - base
        self.length = np.linalg.norm(d)
        self.unit = d / self.length
        self.frame = leg_frame(self.unit)
        self.rod_mass = 0.5 * strut_mass
        transverse = strut_mass * self.length**2 / 96.0
        self.rod_inertia = np.diag([transverse, transverse, 0.0])  # leg-frame axes
        self.lower_com = base + 0.25 * self.length * self.unit
        self.upper_com = platform - 0.25 * self.length * self.unit

    def body_jacobians(self):
        """6x6 maps from the platform twist [v; w] (at o) to the twists [v_c; w] of the lower and
        upper bodies at their centres of mass, at equilibrium (the universal joint's spin
        s = y.(a x du)/|a x u| is zero there, so w_s = u x du)."""
        u, length = self.unit, self.length
        g_p = np.hstack([np.eye(3), -skew(self.platform)])  # v_P = G_P nu (points from o)
        du = (np.eye(3) - np.outer(u, u)) @ g_p / length  # du/dt = du nu
        omega = skew(u) @ du
        lower = np.vstack([-skew(self.lower_com - self.base) @ omega, omega])  # B fixed
        upper = np.vstack([g_p - skew(self.upper_com - self.platform) @ omega, omega])
        return [lower, upper]

    def body_inertia_world(self):
        return self.frame @ self.rod_inertia @ self.frame.T


def mass_matrix(platform, legs):
    m = platform.mass_matrix()
    for leg in legs:
        inertia = np.zeros((6, 6))
        inertia[:3, :3] = leg.rod_mass * np.eye(3)
        inertia[3:, 3:] = leg.body_inertia_world()
        for jac in leg.body_jacobians():
            m += jac.T @ inertia @ jac
    return m


def build(body, legs, nu, with_sensor):
    """The Exudyn system; world axes are the platform's at equilibrium, the origin at o."""
    sc = exu.SystemContainer()
    mbs = sc.AddSystem()
    ground = mbs.CreateGround()
    platform = mbs.CreateRigidBody(
        inertia=RigidBodyInertia(mass=body.mass, inertiaTensor=body.inertia,
                                 com=[0.0, 0.0, 0.0]),
        referencePosition=list(body.com),
        initialVelocity=list(nu[:3] + np.cross(nu[3:], body.com)),
        initialAngularVelocity=list(nu[3:]),
        gravity=[0.0, 0.0, 0.0],
        show=False,
    )
    for leg in legs:
        twists = [jac @ nu for jac in leg.body_jacobians()]
        bodies = []
        for com, twist in zip([leg.lower_com, leg.upper_com], twists):
            bodies.append(mbs.CreateRigidBody(
                inertia=RigidBodyInertia(mass=leg.rod_mass, inertiaTensor=leg.rod_inertia,
                                         com=[0.0, 0.0, 0.0]),
                referencePosition=list(com),
                referenceRotationMatrix=leg.frame,
                initialVelocity=list(twist[:3]),
                initialAngularVelocity=list(twist[3:]),
                gravity=[0.0, 0.0, 0.0],
                show=False,
            ))
        lower, upper = bodies
        x, y, z = leg.frame.T
        # Universal joint: Exudyn's one-rotation-locked GenericJoint keeps t_y0 (the ground's
        # pin a = y) perpendicular to t_z1 (the lower body's cross pin, x up to sign).
        mbs.CreateGenericJoint(itemNumbers=[ground, lower], position=list(leg.base),
                               rotationMatrixAxes=np.column_stack([z, y, -x]),
                               constrainedAxes=[1, 1, 1, 1, 0, 0], show=False)
        mbs.CreateGenericJoint(itemNumbers=[lower, upper],
                               position=list(0.5 * (leg.base + leg.platform)),
                               rotationMatrixAxes=leg.frame,
                               constrainedAxes=[1, 1, 0, 1, 1, 1], show=False)
        mbs.CreateSphericalJoint(itemNumbers=[upper, platform], position=list(leg.platform),
                                 show=False)
        quarter = 0.25 * leg.length
        mbs.CreateSpringDamper(itemNumbers=[lower, upper], localPosition0=[0.0, 0.0, -quarter],
                               localPosition1=[0.0, 0.0, quarter],
                               referenceLength=float(leg.length), stiffness=leg.stiffness,
                               damping=leg.damping, show=False)
    sensors = []
    if with_sensor:
        for kind in [exu.OutputVariableType.Displacement, exu.OutputVariableType.Rotation]:
            sensors.append(mbs.AddSensor(SensorBody(bodyNumber=platform, storeInternal=True,
                                                    localPosition=list(-body.com),
                                                    outputVariableType=kind)))
    mbs.Assemble()
    return mbs, platform, sensors


def newton_tolerance(legs):
    """Newton's absolute tolerance on the force residual (N): ten times its round-off floor,
    k |r| eps (1e7 N/m * 1.3 m * 2.2e-16 = 3e-9 N for the paper's legs). Exudyn's default
    1e-10 lies below the floor, and Newton stalls on a one-direction impulse; 3e-8 N is a
    position error of 3e-15 m."""
    size = max(1.0, max(np.abs(np.concatenate([leg.base, leg.platform])).max() for leg in legs))
    return 10.0 * max(leg.stiffness for leg in legs) * size * np.finfo(float).eps


def settings_for(steps, step_s, spectral_radius, sparse, absolute_tolerance):
    settings = exu.SimulationSettings()
    settings.timeIntegration.numberOfSteps = steps
    settings.timeIntegration.endTime = steps * step_s
    settings.timeIntegration.verboseMode = 0
    settings.timeIntegration.adaptiveStep = False  # a fixed step: the cost is per step
    settings.timeIntegration.generalizedAlpha.spectralRadius = spectral_radius
    settings.timeIntegration.newton.absoluteTolerance = absolute_tolerance
    if sparse:
        settings.linearSolver.solverType = exu.LinearSolverType.EigenSparse
    settings.solution.file.write = False  # no file output in the timing
    settings.solution.sensors.writePeriod = step_s
    return settings


def rotation_vector(r):
    angle = np.arccos(np.clip((np.trace(r) - 1.0) / 2.0, -1.0, 1.0))
    vee = 0.5 * np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    return vee if angle < 1e-12 else vee * angle / np.sin(angle)


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("analyze_json")
    parser.add_argument("--model", metavar="TOML",
                        help="the model file analysed (its [platform] and [legs.strut]); "
                        "default: the paper's platform with --mass-ratio")
    parser.add_argument("--mass-ratio", type=float, default=0.01,
                        help="without --model: each strut's mass over the platform's")
    parser.add_argument("--steps", type=int, default=20_000)
    parser.add_argument("--steps-per-period", type=float, default=200.0,
                        help=f"of {HIGHEST_MASSLESS_HZ} Hz, the benchmark's step")
    parser.add_argument("--dt", type=float, help="the step (s), instead of --steps-per-period")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--spectral-radius", type=float, default=0.9)
    parser.add_argument("--dense", action="store_true",
                        help="Exudyn's EXUdense linear solver (its default) instead of EigenSparse")
    parser.add_argument("--input", choices=INPUTS)
    parser.add_argument("--amplitude", type=float, default=0.01)
    parser.add_argument("--compare", metavar="CSV",
                        help="a `hexaflex simulate --nonlinear` CSV of the same run")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    with open(args.analyze_json) as f:
        analysis = json.load(f)
    unsupported = set(analysis["physics"]) - {"axial legs", "strut mass", "leg dampers"}
    if unsupported:
        sys.exit(f"{args.analyze_json}: physics {sorted(unsupported)}: not modelled here")
    if args.model:
        platform, strut_mass = read_model(args.model)
    else:
        platform, strut_mass = ATHENA, args.mass_ratio * ATHENA.mass
    reference = np.array(analysis["reference_point"])
    legs = [
        Leg(np.array(b) - reference, np.array(p) - reference, strut_mass,
            leg["axial_stiffness_n_per_m"], leg["damping_n_s_per_m"])
        for b, p, leg in zip(analysis["geometry"]["base_points"],
                             analysis["geometry"]["platform_points"], analysis["leg_physics"])
    ]
    m = mass_matrix(platform, legs)
    theirs = np.array(analysis["mass_matrix"])
    mass_matrix_rel = float(np.abs(m - theirs).max() / np.abs(theirs).max())
    if mass_matrix_rel > 1e-9:
        sys.exit(f"the analysis's mass_matrix differs from this model's by {mass_matrix_rel:.1e}"
                 " (relative): not the same platform or strut mass")
    if args.input is None:
        impulse = np.full(6, args.amplitude)
    else:
        impulse = np.zeros(6)
        impulse[INPUTS.index(args.input)] = args.amplitude
    nu = np.linalg.solve(m, impulse)
    tol = newton_tolerance(legs)
    step_s = args.dt if args.dt else 1.0 / (args.steps_per_period * HIGHEST_MASSLESS_HZ)

    # Linearised at rest at equilibrium (Exudyn linearises about the initial state, velocities
    # included: the dampers' forces would enter through them).
    mbs, _, _ = build(platform, legs, np.zeros(6), False)
    frequencies, _ = mbs.ComputeODE2Eigenvalues(convert2Frequencies=True)
    # The constraints projected out leave the mechanism's own degrees of freedom: six.
    frequencies = np.sort(np.array(frequencies))
    if len(frequencies) != 6:
        sys.exit(f"Exudyn's constrained model has {len(frequencies)} modes, not 6")
    expected = np.array(analysis["frequencies_hz"])
    frequency_rel = float(np.max(np.abs(frequencies - expected) / expected))

    best = None
    for _ in range(args.repeat):
        mbs, body, _ = build(platform, legs, nu, False)
        settings = settings_for(args.steps, step_s, args.spectral_radius, not args.dense, tol)
        start = time.perf_counter()
        mbs.SolveDynamic(settings)
        wall = time.perf_counter() - start
        best = wall if best is None else min(best, wall)
    node = mbs.GetObject(body)["nodeNumber"]
    position = np.array(mbs.GetNodeOutput(node, exu.OutputVariableType.Position))
    r = np.array(mbs.GetNodeOutput(node, exu.OutputVariableType.RotationMatrix)).reshape(3, 3)
    rotation = rotation_vector(r)

    history = None
    if args.compare:
        table = np.genfromtxt(args.compare, delimiter=",", names=True)
        times = table["time_s"]
        steps = int(round(times[-1] / step_s))
        if abs(steps * step_s - times[-1]) > 1e-9 * times[-1]:
            sys.exit(f"{args.compare}: its last time {times[-1]} is not a whole number of steps")
        mbs, body, sensors = build(platform, legs, nu, True)
        start = time.perf_counter()
        mbs.SolveDynamic(settings_for(steps, step_s, args.spectral_radius, not args.dense, tol))
        wall = time.perf_counter() - start
        data = [mbs.GetSensorStoredData(s) for s in sensors]
        exu_t = data[0][:, 0]
        # Exudyn's Rotation output: Tait-Bryan angles; for rotations of 1e-6 rad they equal
        # the rotation vector to second order (1e-12 of the angle), below the differences sought.
        exu_dofs = np.hstack([data[0][:, 1:4], data[1][:, 1:4]])
        # The CSV's samples fall on Exudyn's steps (its step a whole multiple of this one);
        # Exudyn's clock drifts by round-off (3e-11 s after 1e6 steps), so the nearest step.
        rows = np.clip(np.searchsorted(exu_t, times - 0.5 * step_s), 0, len(exu_t) - 1)
        if np.abs(exu_t[rows] - times).max() > 0.25 * step_s:
            sys.exit(f"{args.compare}: its samples do not fall on steps of {step_s:e} s")
        theirs_dofs = exu_dofs[rows]
        ours = np.column_stack([table[d] for d in DOFS])
        peaks = np.abs(ours).max(axis=0)
        # Each DOF against its own peak; DOFs under 1e-9 of the largest peak hold round-off
        # only (y, rx, rz after fx) and are left out.
        # (Histories of 1e-12 m or rad, the nonlinear couplings, meet the coordinates' round-off,
        # 2e-16 m on 1 m, at 1e-4 of their peak.)
        compared = [i for i in range(6) if peaks[i] > 1e-9 * peaks.max()]
        difference = np.abs(theirs_dofs - ours).max(axis=0)
        history = {
            "samples": int(len(times)),
            "end_time_s": float(times[-1]),
            "steps": steps,
            "us_per_step_with_sensors": 1e6 * wall / steps,
            "peaks": {DOFS[i]: float(peaks[i]) for i in compared},
            "max_difference": {DOFS[i]: float(difference[i]) for i in compared},
            "max_difference_rel": {DOFS[i]: float(difference[i] / peaks[i]) for i in compared},
        }

    result = {
        "exudyn": exu.__version__,
        "strut_mass_kg": strut_mass,
        "integrator": f"generalizedAlpha, spectral radius {args.spectral_radius}, index 3",
        "linear_solver": "EXUdense" if args.dense else "EigenSparse",
        "steps": args.steps,
        "step_s": step_s,
        "us_per_step": 1e6 * best / args.steps,
        "mass_matrix_rel_to_analysis": mass_matrix_rel,
        "frequencies_hz": list(frequencies),
        "analysis_frequencies_hz": list(expected),
        "frequency_rel_to_analysis": frequency_rel,
        "position_m": list(position),
        "rotation_rad": list(rotation),
    }
    if history is not None:
        result["history"] = history
    if args.json:
        print(json.dumps(result))
        return
    print(f"exudyn {exu.__version__}, struts of {strut_mass:g} kg in two bodies each")
    print(f"steps {args.steps}, step {step_s:.6e} s, end time {args.steps * step_s:.6e} s")
    print(f"SolveDynamic {result['integrator']}, {result['linear_solver']}: "
          f"{result['us_per_step']:.2f} us/step (best of {args.repeat})")
    print(f"mass matrix vs the analysis's: {mass_matrix_rel:.1e} (relative)")
    print("frequencies (Hz):", " ".join(f"{f:.6f}" for f in frequencies))
    print("analysis (Hz):   ", " ".join(f"{f:.6f}" for f in expected))
    print(f"largest relative difference: {frequency_rel:.2e}")
    print("final position (m):", " ".join(f"{x:.12e}" for x in position))
    print("final rotation vector (rad):", " ".join(f"{x:.12e}" for x in rotation))
    if history is not None:
        print(f"history vs {args.compare} ({history['samples']} samples to "
              f"{history['end_time_s']:.6e} s), largest difference over the DOF's peak:")
        for d, v in history["max_difference_rel"].items():
            peak, difference = history["peaks"][d], history["max_difference"][d]
            print(f"  {d}: {v:.3e} ({difference:.3e} of {peak:.6e})")


if __name__ == "__main__":
    main()
