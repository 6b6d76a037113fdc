#!/usr/bin/env python3
"""The Monte Carlo of `hexaflex montecarlo`, written as batched numpy: the referee of its speed.

Usage:
    python3 crates/hexaflex/benches/numpy_montecarlo.py MODEL.toml [--samples N] [--batch B]
        [--hexaflex BINARY] [--seed S]

What it computes, sample by sample (the same model as hexaflex's, see
crates/hexaflex/src/uncertainty/ and crates/hexaflex/src/fast/):

* the deviates: one standard deviation per tolerance of the model's `[tolerances]` table,
  normal or uniform on +-sqrt(3) sigma (numpy's own generator, so not hexaflex's numbers);
  leg stiffness `k = k(l) (1 + s z)` (a beam leg's `k(l) = E A / l` at its as-built length),
  every coordinate of every attachment point (coincident points share their error), leg
  lengths, platform mass, the six inertia entries (relative), the centre of mass;
* the assembly: the base body settles so that every as-built leg spans its as-built points
  (Newton's method on `(|p_i - (R b_i + s)|^2 - l_i^2) / (2 l_i) = 0`, the nominal Jacobian's inverse
  with one refinement per step, as hexaflex does);
* `K` at the centre of mass: axial legs `sum k J^T J`, `J = [u, (p - c) x u]`; beam legs
  (a uniform beam clamped at both ends, Euler-Bernoulli or Timoshenko) the leg's 6x6 end
  stiffness `C_b(l)^-1` in the leg frame (`z_L = u`, `y_L ~ e_z x u`), its axial entry the
  sample's `k`, rotated into the platform frame and transported to the centre of mass;
* `M = diag(m I, I_c)` there, and the generalised eigenvalues by `L = chol(M)`,
  `eigvalsh(L^-1 K L^-T)`.

Samples with impossible parts (non-positive lengths, stiffnesses or mass, an inertia that is not
positive definite or breaks the triangle inequality by more than 1%) are counted and left out.
Features it does not model (joints, leg matrices, preload, gravity, strut masses, a free base)
are refused by name.

It first checks its nominal frequencies (every deviate zero) against `hexaflex analyze --json`
to 1e-9 relative, then runs one thread (OMP/OPENBLAS/MKL_NUM_THREADS=1, set before numpy is
imported) and prints the samples per second.
"""

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import argparse  # noqa: E402
import json  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
import tomllib  # noqa: E402

import numpy as np  # noqa: E402

TRIANGLE_TOLERANCE = 0.01
DEVIATE_KEYS = (
    "leg_stiffness_rel",
    "attachment_point_m",
    "leg_length_m",
    "mass_rel",
    "inertia_rel",
    "center_of_mass_m",
)


def refuse(message):
    sys.exit(f"numpy_montecarlo: {message}")


class Model:
    """The nominal parts of a model file, from the file and from `hexaflex analyze --json`."""

    def __init__(self, path, binary):
        with open(path, "rb") as f:
            self.file = tomllib.load(f)
        out = subprocess.run(
            [binary, "analyze", path, "--json"], capture_output=True, text=True, check=True
        )
        self.analysis = json.loads(out.stdout)
        legs = self.file.get("legs", {})
        for key in ("per_leg", "joints", "matrix", "modal_summary", "strut", "preload"):
            if key in legs:
                refuse(f"legs.{key} is not modelled here")
        if self.file.get("base", {}).get("kind", "fixed") != "fixed":
            refuse("a free base is not modelled here")
        gravity = self.file.get("environment", {}).get("gravity", [0, 0, 0])
        if any(g != 0 for g in gravity):
            refuse("environment.gravity is not modelled here")
        g = self.analysis["geometry"]
        self.base = np.array(g["base_points"], dtype=float)
        self.platform = np.array(g["platform_points"], dtype=float)
        self.lengths = np.array(g["leg_lengths_m"], dtype=float)
        self.kind = legs.get("kind", "axial")
        if "stiffness" in legs:
            self.ea = None
            self.k = np.full(6, float(legs["stiffness"]))
        else:
            self.ea = float(legs["youngs_modulus"]) * float(legs["cross_section"])
            self.k = self.ea / self.lengths
        self.beam = self.kind == "beam" and "end_conditions" in legs
        if self.beam:
            if legs["end_conditions"] != "clamped":
                refuse("only beam legs clamped at both ends are modelled here")
            e = float(legs["youngs_modulus"])
            a = float(legs["cross_section"])
            if "shear_modulus" in legs:
                g_mod = float(legs["shear_modulus"])
                nu = e / (2 * g_mod) - 1
            else:
                nu = float(legs.get("poissons_ratio", 0.3))
                g_mod = e / (2 * (1 + nu))
            if legs.get("section") == "solid-circle":
                ix = iy = a * a / (4 * np.pi)
                j = 2 * ix
                kappa = 6 * (1 + nu) / (7 + 6 * nu)
            else:
                ix = float(legs["second_moment_x"])
                iy = float(legs.get("second_moment_y", ix))
                j = float(legs["torsion_constant"])
                kappa = float(legs.get("shear_coefficient", 5 / 6))
            timoshenko = legs.get("beam_theory", "euler-bernoulli") == "timoshenko"
            kappa = float(legs.get("shear_coefficient", kappa))
            self.section = (e, g_mod, a, ix, iy, j, kappa if timoshenko else None)
        elif self.kind == "beam" and any(
            k in legs for k in ("second_moment_x", "section", "beam_theory")
        ):
            refuse("beam legs without end_conditions are not modelled here")
        p = self.file["platform"]
        self.mass = float(p["mass"])
        i = np.array(p["inertia"], dtype=float)
        self.inertia = np.array([i[0, 0], i[1, 1], i[2, 2], i[0, 1], i[0, 2], i[1, 2]])
        self.com = np.array(p.get("center_of_mass", [0.0, 0.0, 0.0]), dtype=float)
        t = self.file.get("tolerances", {})
        for key in ("bending_stiffness_rel", "joint_stiffness_rel", "strut_mass_rel", "preload_n"):
            if t.get(key, 0) != 0:
                refuse(f"tolerances.{key} is not modelled here")
        self.tol = {k: float(t.get(k, 0.0)) for k in DEVIATE_KEYS}
        self.distribution = t.get("distribution", "normal")
        u = (self.platform - self.base) / self.lengths[:, None]
        self.j0_inv = np.linalg.inv(np.concatenate([u, cross(self.platform, u)], axis=1))
        # Coincident points share their errors: the first end at the same nominal point.
        self.owner = []
        for ends in (self.base, self.platform):
            self.owner.append(
                [next(f for f in range(6) if np.array_equal(ends[f], ends[e])) for e in range(6)]
            )


def deviates(rng, model, n):
    """n samples' unit deviates: 6 stiffness, 18 base, 18 platform, 6 lengths, 1 + 6 + 3."""
    if model.distribution == "uniform":
        return np.sqrt(3.0) * (2.0 * rng.random((n, 58)) - 1.0)
    return rng.standard_normal((n, 58))


def positive_definite(xx, yy, zz, xy, xz, yz):
    """Whether symmetric 3x3 tensors are positive definite (LDL^T pivots), elementwise."""
    with np.errstate(divide="ignore", invalid="ignore"):
        d2 = yy - xy * xy / xx
        l32 = (yz - xz * xy / xx) / d2
        d3 = zz - xz * xz / xx - l32 * l32 * d2
    return (xx > 0) & (d2 > 0) & (d3 > 0)


def parts(model, z):
    """The as-built parts of n samples and which are physically possible."""
    t = model.tol
    n = z.shape[0]
    point = t["attachment_point_m"]
    base = model.base[None] + point * z[:, 6:24].reshape(n, 6, 3)[:, model.owner[0]]
    platform = model.platform[None] + point * z[:, 24:42].reshape(n, 6, 3)[:, model.owner[1]]
    lengths = model.lengths[None] + t["leg_length_m"] * z[:, 42:48]
    k_of_l = model.ea / lengths if model.ea is not None else model.k[None]
    k = k_of_l * (1.0 + t["leg_stiffness_rel"] * z[:, 0:6])
    mass = model.mass * (1.0 + t["mass_rel"] * z[:, 48])
    inertia = model.inertia[None] * (1.0 + t["inertia_rel"] * z[:, 49:55])
    com = model.com[None] + t["center_of_mass_m"] * z[:, 55:58]
    # Positive definite, and every principal moment at most (1 + t) / (2 + t) of the trace
    # (the triangle inequality with its tolerance): c tr(I) 1 - I positive definite.
    c = (1 + TRIANGLE_TOLERANCE) / (2 + TRIANGLE_TOLERANCE) * inertia[:, :3].sum(1)
    ok = (lengths > 0).all(1) & (k > 0).all(1) & (mass > 0)
    ok &= positive_definite(*inertia.T)
    ok &= positive_definite(c - inertia[:, 0], c - inertia[:, 1], c - inertia[:, 2], *(-inertia[:, 3:].T))
    tensor = inertia[:, [0, 3, 4, 3, 1, 5, 4, 5, 2]].reshape(n, 3, 3)
    return base, platform, lengths, k, mass, tensor, com, ok


def cross(a, b):
    """a x b over the last axis."""
    return np.stack(
        [
            a[..., 1] * b[..., 2] - a[..., 2] * b[..., 1],
            a[..., 2] * b[..., 0] - a[..., 0] * b[..., 2],
            a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0],
        ],
        axis=-1,
    )


def assemble(model, base, platform, lengths, tolerance=1e-13, max_iterations=50):
    """The leg vectors p_i - (R b_i + s) at the assembled pose: Newton's method on
    rho_i = (|L_i|^2 - l_i^2) / (2 l_i), each step solved from the nominal Jacobian's inverse
    with one refinement (the method of crates/hexaflex/src/fast/kinematics.rs)."""
    n = base.shape[0]
    rot = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    s = np.zeros((n, 3))
    j0_inv_t = model.j0_inv.T
    scale = tolerance * np.abs(model.platform).max()
    for _ in range(max_iterations):
        turned = base @ np.swapaxes(rot, 1, 2)
        legs = platform - turned - s[:, None, :]
        rho = ((legs * legs).sum(2) - lengths**2) / (2 * lengths)
        if np.all(np.abs(rho[np.isfinite(rho)]) <= scale):
            break
        zz = rho @ j0_inv_t
        jac = np.concatenate([legs, cross(turned, legs)], axis=2) / lengths[..., None]
        w = (jac @ zz[..., None])[..., 0] - rho
        d = zz - w @ j0_inv_t
        s += d[:, :3]
        half = 0.5 * d[:, 3:]
        inv_n = 1.0 / np.sqrt(1.0 + (half**2).sum(1))
        v = half * inv_n[:, None]
        x, y, z = v[:, 0], v[:, 1], v[:, 2]
        q = np.empty((n, 3, 3))
        q[:, 0, 0], q[:, 0, 1], q[:, 0, 2] = 1 - 2 * (y * y + z * z), 2 * (x * y - inv_n * z), 2 * (x * z + inv_n * y)
        q[:, 1, 0], q[:, 1, 1], q[:, 1, 2] = 2 * (x * y + inv_n * z), 1 - 2 * (x * x + z * z), 2 * (y * z - inv_n * x)
        q[:, 2, 0], q[:, 2, 1], q[:, 2, 2] = 2 * (x * z - inv_n * y), 2 * (y * z + inv_n * x), 1 - 2 * (x * x + y * y)
        rot = q @ rot
    return legs


def skew(r):
    out = np.zeros(r.shape[:-1] + (3, 3))
    out[..., 0, 1], out[..., 0, 2] = -r[..., 2], r[..., 1]
    out[..., 1, 0], out[..., 1, 2] = r[..., 2], -r[..., 0]
    out[..., 2, 0], out[..., 2, 1] = -r[..., 1], r[..., 0]
    return out


def beam_leg_frame_stiffness(model, l, k):
    """The clamped-clamped beam's end stiffness C_b(l)^-1 (leg frame), axial entry k."""
    e, g_mod, a, ix, iy, j, kappa = model.section
    shear = 0.0 if kappa is None else l / (kappa * g_mod * a)
    c = np.zeros(l.shape + (6, 6))
    c[..., 0, 0] = l**3 / (3 * e * iy) + shear
    c[..., 1, 1] = l**3 / (3 * e * ix) + shear
    c[..., 2, 2] = l / (e * a)
    c[..., 3, 3] = l / (e * ix)
    c[..., 4, 4] = l / (e * iy)
    c[..., 5, 5] = l / (g_mod * j)
    c[..., 0, 4] = c[..., 4, 0] = l * l / (2 * e * iy)
    c[..., 1, 3] = c[..., 3, 1] = -l * l / (2 * e * ix)
    kl = np.linalg.inv(c)
    kl[..., 2, 2] = k  # the axial term decouples: E A / l (1 + s z)
    return kl


def stiffness(model, legs, platform, k, com):
    """K at the centre of mass, (n, 6, 6)."""
    length = np.linalg.norm(legs, axis=2)
    u = legs / length[..., None]
    r = platform - com[:, None, :]
    if not model.beam:
        jac = np.concatenate([u, cross(r, u)], axis=2)
        return np.swapaxes(jac * k[..., None], 1, 2) @ jac
    # Leg frame: z = u, y ~ e_z x u, x = y x z; R6 = diag(R, R); T(r) = [[I, -[r]x], [0, I]].
    y = cross(np.array([0.0, 0.0, 1.0]), u)
    y /= np.linalg.norm(y, axis=2)[..., None]
    x = cross(y, u)
    rot = np.stack([x, y, u], axis=3)
    r6 = np.zeros(rot.shape[:2] + (6, 6))
    r6[..., :3, :3] = rot
    r6[..., 3:, 3:] = rot
    kl = beam_leg_frame_stiffness(model, length, k)
    kp = r6 @ kl @ np.swapaxes(r6, -1, -2)
    t = np.broadcast_to(np.eye(6), kp.shape).copy()
    t[..., :3, 3:] = -skew(r)
    return (np.swapaxes(t, -1, -2) @ kp @ t).sum(axis=1)


def frequencies(model, z):
    """Six frequencies (Hz) of each sample whose parts are possible, and the validity mask."""
    base, platform, lengths, k, mass, tensor, com, ok = parts(model, z)
    legs = assemble(model, base, platform, lengths)
    kc = stiffness(model, legs, platform, k, com)
    m = np.zeros_like(kc)
    m[:, [0, 1, 2], [0, 1, 2]] = mass[:, None]
    m[:, 3:, 3:] = tensor
    m[~ok] = np.eye(6)
    kc[~ok] = np.eye(6)
    linv = np.linalg.inv(np.linalg.cholesky(m))
    a = linv @ kc @ np.swapaxes(linv, -1, -2)
    lam = np.linalg.eigvalsh(a)
    return np.sqrt(np.clip(lam, 0, None)) / (2 * np.pi), ok


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("model")
    ap.add_argument("--samples", type=int, default=4_000_000)
    ap.add_argument("--batch", type=int, default=100_000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--hexaflex", default="target/release/hexaflex")
    args = ap.parse_args()
    model = Model(args.model, args.hexaflex)
    nominal, _ = frequencies(model, np.zeros((1, 58)))
    reference = np.array(model.analysis["frequencies_hz"])
    error = np.max(np.abs(nominal[0] - reference) / reference)
    print(f"nominal frequencies (Hz): {' '.join(f'{f:.9f}' for f in nominal[0])}")
    print(f"hexaflex analyze --json: {' '.join(f'{f:.9f}' for f in reference)}")
    print(f"largest relative difference {error:.2e} ({'ok' if error <= 1e-9 else 'FAILED'}, 1e-9)")
    if error > 1e-9:
        sys.exit(1)
    rng = np.random.default_rng(args.seed)
    total = np.zeros(6)
    total2 = np.zeros(6)
    valid = 0
    start = time.perf_counter()
    done = 0
    while done < args.samples:
        n = min(args.batch, args.samples - done)
        f, ok = frequencies(model, deviates(rng, model, n))
        f = f[ok]
        total += f.sum(0)
        total2 += (f**2).sum(0)
        valid += len(f)
        done += n
    wall = time.perf_counter() - start
    mean = total / valid
    std = np.sqrt((total2 / valid - mean**2) * valid / (valid - 1))
    print(f"mean (Hz): {' '.join(f'{v:.4f}' for v in mean)}")
    print(f"std  (Hz): {' '.join(f'{v:.4f}' for v in std)}")
    print(f"failed samples: {args.samples - valid}")
    print(
        f"{args.samples} samples in {wall:.3f} s: {args.samples / wall / 1e3:.1f} thousand "
        "samples per second (numpy, 1 thread)"
    )


if __name__ == "__main__":
    main()
