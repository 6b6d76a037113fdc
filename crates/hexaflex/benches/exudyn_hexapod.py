"""Exudyn on the same massless hexapod as the `multibody_step` benchmark, for a side-by-side
measurement of the cost per step (a tool nobody here wrote).

The paper's hexapod (examples/athena.toml): a rigid platform (10 kg, inertia diag(5.62, 5.62,
11.25) kg m^2 about its centre of mass at the reference point) on six axial spring-dampers
k = E A / l = 70e9 * 1e-4 / 0.685 N/m between the attachment points, no gravity, after the
impulse 0.01 (N s, N m s) in every direction, integrated by Exudyn's explicit RK44 (Lie-group
rotation-vector node) at 200 steps per period of the highest mode (399.7358 Hz), as the Rust
benchmark does. The attachment points come from `hexaflex analyze --json`.

    hexaflex analyze -q --json > athena.json
    python3 crates/hexaflex/benches/exudyn_hexapod.py athena.json [--steps 200000]

Prints Exudyn's version, the wall time of `SolveDynamic` per step (us) and the platform's
displacement at the end, which `hexaflex simulate --nonlinear` can be compared with:

    hexaflex simulate --nonlinear --input fx --amplitude ... (see --compare)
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
    args = parser.parse_args()
    with open(args.analyze_json) as f:
        analysis = json.load(f)
    base = np.array(analysis["geometry"]["base_points"])
    platform = np.array(analysis["geometry"]["platform_points"])
    lengths = np.linalg.norm(platform - base, axis=1)
    k = 70e9 * 1e-4 / 0.685
    mass = 10.0
    inertia = np.diag([5.62, 5.62, 11.25])
    impulse = np.full(6, 0.01)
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
                bodyNumbers=[ground, body],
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
        settings.timeIntegration.explicitIntegration.useLieGroupIntegration = True
        settings.solutionSettings.writeSolutionToFile = False
        start = time.perf_counter()
        mbs.SolveDynamic(settings, solverType=exu.DynamicSolverType.RK44)
        wall = time.perf_counter() - start
        best = wall if best is None else min(best, wall)
        node = mbs.GetObject(body)["nodeNumber"]
        position = mbs.GetNodeOutput(node, exu.OutputVariableType.Position)
        rotation = mbs.GetNodeOutput(node, exu.OutputVariableType.Coordinates)[3:6]
    print(f"exudyn {exu.__version__}")
    print(f"steps {args.steps}, step {step_s:.6e} s, end time {args.steps * step_s:.6e} s")
    print(f"SolveDynamic RK44: {1e6 * best / args.steps:.2f} us/step (best of {args.repeat})")
    print("final position (m):", " ".join(f"{x:.12e}" for x in position))
    print("final rotation vector (rad):", " ".join(f"{x:.12e}" for x in rotation))


if __name__ == "__main__":
    main()
