//! A beam strut discretised into rigid segments joined by the section's springs (a Hencky bar
//! chain with shear), between its end joints: a leg stiffness computed from rigid-body mechanics
//! alone, which converges to the beam's closed forms ([`crate::leg::beam`], [`crate::leg::chain`])
//! as the segments shrink. [`super::Hexapod::try_new_segmented`] gives the multibody model these
//! legs, so that its linearisation converges to the equivalent model's `K` at an observed order.
//!
//! # Model
//!
//! In the leg frame (`z` along the leg, length `l`), `n` springs sit at the segment midpoints
//! `s_j = (j - ½) h`, `h = l / n`, joining `n + 1` rigid pieces (two half segments at the ends).
//! Spring `j` resists the relative twist `q_j` of its two pieces at `s_j` with
//!
//! ```text
//! diag(κGA/h, κGA/h, EA/h, EI_x/h, EI_y/h, GJ/h)     (Timoshenko; Euler-Bernoulli: no shear slip)
//! ```
//!
//! and the end joints (rigid in translation) add their rotations with the joints' springs (a
//! rigid rotation is no freedom, a free one a spring of stiffness zero). For small motions the platform end's twist is the sum of the relative twists carried
//! to it, `x = Σ_j A_j q_j`, `A_j = [[1, -[d_j]×], [0, 1]]`, `d_j = (0, 0, l - s_j)`. The leg's
//! stiffness is the minimum of the strain energy `½ Σ_j k_j q_j²` at a given `x` (every
//! coordinate is its own spring). The springs in series have the compliance `C = Σ_{k_j > 0}
//! a_j a_jᵀ / k_j` at the tip; the free rotations (`k_j = 0`, columns `A₀`) let the tip move in
//! `range(A₀)` at no cost, so with `P` an orthonormal basis of `null(A₀ᵀ)`
//!
//! ```text
//! K_L = P (Pᵀ C P)⁻¹ Pᵀ,     q_j = a_jᵀ K_L x / k_j  (springs),     q₀ = A₀⁺ (1 - C K_L) x  (free)
//! ```
//!
//! (`q = B x`, the elastic solution; two free torsion joints share the strut's spin by the
//! pseudo-inverse, which leaves the leg's torsion free). A tension `T` adds `½ T Σ_p h_p |θ_p|²`,
//! `θ_p` the lateral (`x`, `y`) rotation of piece `p` (the sum of the rotations before it) and
//! `h_p` its length: the shortening of the chain's chord that the tension works against. Its
//! first-order term at the elastic solution is the consistent geometric stiffness
//! `G = T Σ_p h_p Bᵀ s_p s_pᵀ B` of the discretised leg, which
//! [`crate::preload::leg_geometric_stiffness`] gives in closed form for an Euler-Bernoulli beam
//! (its Timoshenko form counts the shear in the bending shape, an approximation, so the two
//! differ there by the shear's share).
//!
//! The midpoint springs make the compliance a midpoint rule of the beam's flexibility integral,
//! so the error falls as `h²`. The cost is linear in the number of segments. Written by hand: no
//! crate builds a Hencky chain, and the algebra is a few 6x6 blocks (nalgebra).

use nalgebra::DMatrix;

use crate::leg::beam::{BeamSection, BeamTheory};
use crate::leg::joint::Rotational;
use crate::leg::{LegChain, LegElastic, LegProperties, Strut};
use crate::math::{Mat6, Vec6};

/// One generalised coordinate: which relative twist (`joint` 0 the base joint, `1..=n` the
/// springs, `n + 1` the platform joint), which component (0-5), its stiffness.
struct Coordinate {
    joint: usize,
    component: usize,
    stiffness: f64,
}

/// The discretised leg's stiffness at its platform point in the leg frame: the elastic `K_L`
/// and the geometric stiffness under `tension_n` to first order (module doc). `None` unless the
/// leg is a beam strut between joints (`segments ≥ 1`).
pub fn segmented_leg_stiffness(
    properties: &LegProperties,
    length_m: f64,
    tension_n: f64,
    segments: usize,
) -> Option<(Mat6, Mat6)> {
    let (chain, beam) = beam_strut(properties)?;
    if segments == 0 {
        return None;
    }
    let n = segments;
    let l = length_m;
    let h = l / n as f64;
    let e = beam.youngs_modulus_pa();
    let g = beam.shear_modulus_pa();
    let a = beam.area_m2();
    let [ix, iy] = beam.second_moments_m4();
    let shear = match beam.theory() {
        BeamTheory::EulerBernoulli => None,
        BeamTheory::Timoshenko { shear_coefficient } => Some(shear_coefficient * g * a / h),
    };
    let mut coordinates = Vec::new();
    joint_coordinates(chain, 0, &mut coordinates);
    for j in 1..=n {
        let spring = [
            shear,
            shear,
            Some(e * a / h),
            Some(e * ix / h),
            Some(e * iy / h),
            Some(g * beam.torsion_constant_m4() / h),
        ];
        for (component, k) in spring.iter().enumerate() {
            if let Some(stiffness) = *k {
                coordinates.push(Coordinate {
                    joint: j,
                    component,
                    stiffness,
                });
            }
        }
    }
    joint_coordinates(chain, n + 1, &mut coordinates);
    let position = |joint: usize| match joint {
        0 => 0.0,
        j if j > n => l,
        j => (j as f64 - 0.5) * h,
    };
    // Column of A: the unit relative twist carried to the tip.
    let column = |c: &Coordinate| {
        let d = l - position(c.joint);
        let mut a = Vec6::zeros();
        a[c.component] = 1.0;
        match c.component {
            3 => a[1] = -d, // θx × (0, 0, d) = (0, -θx d, 0)
            4 => a[0] = d,  // θy × (0, 0, d) = (θy d, 0, 0)
            _ => {}
        }
        a
    };
    let columns: Vec<Vec6> = coordinates.iter().map(column).collect();
    // The springs' compliance at the tip, and what the free rotations let the tip do.
    let mut compliance = Mat6::zeros();
    let mut free = Vec::new();
    for (c, a) in coordinates.iter().zip(&columns) {
        if c.stiffness > 0.0 {
            compliance += a * a.transpose() / c.stiffness;
        } else {
            free.push(*a);
        }
    }
    let mechanism = DMatrix::from_fn(6, free.len(), |r, c| free[c][r]);
    let (constrained, mechanism_inverse) = if free.is_empty() {
        (DMatrix::identity(6, 6), DMatrix::zeros(0, 6))
    } else {
        // null(A₀ᵀ): the eigenvectors of A₀ A₀ᵀ with no eigenvalue.
        let gram = &mechanism * mechanism.transpose();
        let eigen = nalgebra::SymmetricEigen::new(gram);
        let largest = eigen.eigenvalues.max().max(f64::MIN_POSITIVE);
        let tolerance = 1e-12 * largest.sqrt();
        let null: Vec<usize> = (0..6)
            .filter(|&i| eigen.eigenvalues[i] <= 1e-24 * largest)
            .collect();
        let basis = DMatrix::from_fn(6, null.len(), |r, c| eigen.eigenvectors[(r, null[c])]);
        (basis, mechanism.pseudo_inverse(tolerance).ok()?)
    };
    let c = DMatrix::from_fn(6, 6, |r, col| compliance[(r, col)]);
    let reduced = constrained.transpose() * &c * &constrained;
    let k = &constrained * reduced.try_inverse()? * constrained.transpose();
    let k = Mat6::from_fn(|r, col| k[(r, col)]);
    // The elastic solution for each unit tip twist: the springs carry the tip wrench `K x`,
    // the free rotations the rest of `x`; then each piece's lateral rotation, accumulated along
    // the chain, and the tension's first-order term.
    let mut geometric = Mat6::zeros();
    let mut rotation = [Vec6::zeros(); 2];
    let mut free_index = 0;
    let mut shares = Vec::with_capacity(coordinates.len());
    let absorbed = &mechanism_inverse
        * (DMatrix::identity(6, 6) - &c * DMatrix::from_fn(6, 6, |r, col| k[(r, col)]));
    for (coordinate, a) in coordinates.iter().zip(&columns) {
        // Row of B: the coordinate's value for each unit tip twist.
        let row = if coordinate.stiffness > 0.0 {
            (k * a / coordinate.stiffness).transpose()
        } else {
            free_index += 1;
            nalgebra::RowVector6::from_fn(|_, col| absorbed[(free_index - 1, col)])
        };
        shares.push(row);
    }
    let mut next = 0;
    for p in 0..=n {
        while next < coordinates.len() && coordinates[next].joint <= p {
            if let axis @ (3 | 4) = coordinates[next].component {
                rotation[axis - 3] += shares[next].transpose();
            }
            next += 1;
        }
        let piece = if p == 0 || p == n { 0.5 * h } else { h };
        for r in &rotation {
            geometric += piece * r * r.transpose();
        }
    }
    let geometric = geometric * tension_n;
    Some((
        (k + k.transpose()) * 0.5,
        (geometric + geometric.transpose()) * 0.5,
    ))
}

/// The leg's chain and its beam, when the leg is a beam strut between joints.
pub fn beam_strut(properties: &LegProperties) -> Option<(&LegChain, &BeamSection)> {
    match &properties.elastic {
        LegElastic::Chain(chain) => match chain.strut() {
            Strut::Beam(beam) => Some((chain, beam)),
            Strut::Rigid => None,
        },
        _ => None,
    }
}

/// The rotational coordinates of an end joint (`joint` its index), its rigid rotations left
/// out.
fn joint_coordinates(chain: &LegChain, joint: usize, out: &mut Vec<Coordinate>) {
    let end = if joint == 0 {
        chain.base()
    } else {
        chain.platform()
    };
    for (component, rotation) in [(3, end.bending), (4, end.bending), (5, end.torsion)] {
        if let Rotational::Spring { n_m_per_rad } = rotation {
            out.push(Coordinate {
                joint,
                component,
                stiffness: n_m_per_rad,
            });
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::leg::joint::Joint;
    use crate::leg::{AxialStiffness, LegChain};
    use crate::preload::leg_geometric_stiffness;

    fn leg(theory: BeamTheory, base: Joint, platform: Joint) -> LegProperties {
        let beam = BeamSection::try_new(70e9, 26e9, 1e-4, [8e-10, 1.1e-9], 1.5e-9, theory).unwrap();
        let mut props = LegProperties::new(AxialStiffness::Beam {
            youngs_modulus_pa: 70e9,
            cross_section_m2: 1e-4,
        });
        props.elastic =
            LegElastic::Chain(LegChain::try_new(Strut::Beam(beam), base, platform).unwrap());
        props
    }

    fn flexure(bending: f64, torsion: f64) -> Joint {
        Joint {
            bending: Rotational::Spring {
                n_m_per_rad: bending,
            },
            torsion: Rotational::Spring {
                n_m_per_rad: torsion,
            },
        }
    }

    #[test]
    fn the_discretised_strut_converges_to_the_closed_forms_at_order_two() {
        let clamped = Joint {
            bending: Rotational::Rigid,
            torsion: Rotational::Rigid,
        };
        let timoshenko = BeamTheory::Timoshenko {
            shear_coefficient: 0.85,
        };
        let cases = [
            (
                "clamped Euler-Bernoulli",
                leg(BeamTheory::EulerBernoulli, clamped, clamped),
            ),
            ("clamped Timoshenko", leg(timoshenko, clamped, clamped)),
            (
                "flexures",
                leg(
                    BeamTheory::EulerBernoulli,
                    flexure(300.0, 80.0),
                    flexure(150.0, 40.0),
                ),
            ),
            (
                "clamped to spherical",
                leg(BeamTheory::EulerBernoulli, clamped, Joint::SPHERICAL),
            ),
            (
                "spherical to flexure",
                leg(timoshenko, Joint::SPHERICAL, flexure(200.0, 0.0)),
            ),
            (
                "flexures free in torsion",
                leg(
                    BeamTheory::EulerBernoulli,
                    flexure(300.0, 0.0),
                    flexure(150.0, 0.0),
                ),
            ),
        ];
        let l = 0.685;
        let t = 250.0;
        for (name, props) in cases {
            let k = props.leg_frame_stiffness(l);
            let g = leg_geometric_stiffness(&props, l, t);
            // Each entry against its own scale, sqrt(K_ii K_jj): the bending and torsion terms
            // are 1e-5 of the axial one.
            let scaled = |d: Mat6, m: &Mat6| {
                let s = Vec6::from_fn(|i, _| 1.0 / m[(i, i)].abs().max(1e-12 * m.amax()).sqrt());
                Mat6::from_fn(|i, j| d[(i, j)] * s[i] * s[j]).amax()
            };
            let error = |n: usize| {
                let (kn, gn) = segmented_leg_stiffness(&props, l, t, n).unwrap();
                (scaled(kn - k, &k), scaled(gn - g, &g))
            };
            let (k16, g16) = error(16);
            let (k32, g32) = error(32);
            let order_k = (k16 / k32).log2();
            eprintln!("{name}: K {k16:e} -> {k32:e} (order {order_k:.3}), G {g16:e} -> {g32:e}");
            assert!((1.9..2.1).contains(&order_k), "{name}: K order {order_k}");
            assert!(k32 < 2e-3, "{name}: K error {k32:e}");
            if !matches!(props.elastic, LegElastic::Chain(c) if matches!(c.strut(), Strut::Beam(b) if b.theory() != BeamTheory::EulerBernoulli))
            {
                let order_g = (g16 / g32).log2();
                assert!((1.9..2.1).contains(&order_g), "{name}: G order {order_g}");
            }
        }
    }
}
