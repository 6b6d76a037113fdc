"""Exudyn on the same massless hexapod as the `multibody_step` benchmark, for a side-by-side
measurement of the cost per step (a tool nobody here wrote).

The paper's hexapod (examples/athena.toml): a rigid platform (10 kg, inertia diag(5.62, 5.62,
11.25) kg m^2 about its centre of mass at the reference point) on six axial spring-dampers
k = E A / l = 70e9 * 1e-4 / 0.685 N/m between the attachment points, no gravity, after the
impulse 0.01 (N s, N m s) in every direction, integrated by Exudyn's explicit RK44 (a
rotation-vector node, its rotation vector integrated as coordinates) at 200 steps per period
of the highest mode (399.7358 Hz), as the Rust benchmark does. The attachment points come from `hexaflex analyze --json`.

    hexaflex analyze -q --json > athena.json
    python3 crates/hexaflex/benches/exudyn_hexapod.py athena.json [--steps 200000]

Prints Exudyn's version, the wall time of `SolveDynamic` per step (us) and the platform's
displacement at the end; `--input tx --amplitude 0.01` loads one direction only, as
`hexaflex simulate --nonlinear --input tx --amplitude 0.01` does (the CLI's test
`the_nonlinear_model_agrees_with_exudyn` compares the two), and `--json` prints the results as
one JSON object.
"""

import argparse
import json
import time

import numpy as np
import exudyn as exu
from exudyn.utilities import RigidBodyInertia


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("analyze_json")
    parser.add_argument("--steps", type=int, default=200_000)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--input", choices=["fx", "fy", "fz", "tx", "ty", "tz"])
    parser.add_argument("--amplitude", type=float, default=0.01)
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args()
    with open(args.analyze_json) as f:
        analysis = json.load(f)
    base = np.array(analysis["geometry"]["base_points"])
    platform = np.array(analysis["geometry"]["platform_points"])
    lengths = np.linalg.norm(platform - base, axis=1)
    k = 70e9 * 1e-4 / 0.685
    mass = 10.0
    inertia = np.diag([5.62, 5.62, 11.25])
    if args.input is None:
        impulse = np.full(6, args.amplitude)
    else:
        impulse = np.zeros(6)
        impulse[["fx", "fy", "fz", "tx", "ty", "tz"].index(args.input)] = args.amplitude
    velocity = impulse[:3] / mass
    angular_velocity = np.linalg.solve(inertia, impulse[3:])
    step_s = 1.0 / (200.0 * 399.7358)

    best = None
    for _ in range(args.repeat):
        sc = exu.SystemContainer()
        mbs = sc.AddSystem()
        ground = mbs.CreateGround()
        body = mbs.CreateRigidBody(
            inertia=RigidBodyInertia(mass=mass, inertiaTensor=inertia, com=[0.0, 0.0, 0.0]),
            referencePosition=[0.0, 0.0, 0.0],
            initialVelocity=list(velocity),
            initialAngularVelocity=list(angular_velocity),
            gravity=[0.0, 0.0, 0.0],
            nodeType=exu.NodeType.RotationRotationVector,
        )
        for i in range(6):
            mbs.CreateSpringDamper(
                itemNumbers=[ground, body],
                localPosition0=list(base[i]),
                localPosition1=list(platform[i]),
                referenceLength=float(lengths[i]),
                stiffness=k,
                damping=0.0,
                show=False,
            )
        mbs.Assemble()
        settings = exu.SimulationSettings()
        settings.timeIntegration.numberOfSteps = args.steps
        settings.timeIntegration.endTime = args.steps * step_s
        settings.timeIntegration.verboseMode = 0
        # The rotation vector integrated as coordinates: with Lie-group integration switched on,
        # this node (as CreateRigidBody makes it) did not rotate at all in Exudyn 1.13.6.
        settings.timeIntegration.explicitIntegration.useLieGroupIntegration = False
        settings.solutionSettings.writeSolutionToFile = False  # no file output in the timing
        start = time.perf_counter()
        mbs.SolveDynamic(settings, solverType=exu.DynamicSolverType.RK44)
        wall = time.perf_counter() - start
        best = wall if best is None else min(best, wall)
        node = mbs.GetObject(body)["nodeNumber"]
        position = np.array(mbs.GetNodeOutput(node, exu.OutputVariableType.Position))
        r = np.array(mbs.GetNodeOutput(node, exu.OutputVariableType.RotationMatrix)).reshape(3, 3)
        # log R for a small rotation (the vee of the skew part, exact to third order).
        angle = np.arccos(np.clip((np.trace(r) - 1.0) / 2.0, -1.0, 1.0))
        vee = 0.5 * np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
        rotation = vee if angle < 1e-12 else vee * angle / np.sin(angle)
    if args.json:
        print(json.dumps({
            "exudyn": exu.__version__,
            "steps": args.steps,
            "step_s": step_s,
            "us_per_step": 1e6 * best / args.steps,
            "position_m": list(position),
            "rotation_rad": list(rotation),
        }))
        return
    print(f"exudyn {exu.__version__}")
    print(f"steps {args.steps}, step {step_s:.6e} s, end time {args.steps * step_s:.6e} s")
    print(f"SolveDynamic RK44: {1e6 * best / args.steps:.2f} us/step (best of {args.repeat})")
    print("final position (m):", " ".join(f"{x:.12e}" for x in position))
    print("final rotation vector (rad):", " ".join(f"{x:.12e}" for x in rotation))


if __name__ == "__main__":
    main()
