//! The fast path of the whole fixed-base model: every leg's 6x6 stiffness (beam bending, shear
//! and torsion, flexure joints, a given leg matrix), the geometric stiffness of preloads and
//! gravity, and strut masses, [`LANES`] samples at a time.
//!
//! # Equations
//!
//! Everything is expressed at the reference point `o` (the general path's frame,
//! [`crate::assembled`]). For each lane, with the assembled leg vectors `L_i` from
//! [`super::kinematics`], `l_i = |L_i|`, `u_i = L_i / l_i`, the leg frame `x_i, y_i, u_i`
//! ([`crate::geometry::leg_frame`]: `y ∝ e_z × u`, `x = y × u`) and `r_i = p_i - o`:
//!
//! ```text
//! K = Σᵢ Wᵢ K_L,i Wᵢᵀ + K_G,     Wᵢ = T(rᵢ)ᵀ R₆,ᵢ = [w₀ … w₅]
//! w_d = [a_d; rᵢ × a_d] (d = 0, 1, 2),  w_d = [0; a_{d-3}] (d = 3, 4, 5),  a = (x, y, u)
//! ```
//!
//! which is Eqs. 25-26 (`T(r)ᵀ R₆ K_L R₆ᵀ T(r)`) written as the sum over the leg-frame entries
//! `K_L[d][e] w_d w_eᵀ`, skipping the entries that are structurally zero.
//!
//! The leg-frame stiffness `K_L,i` is the leg's ([`crate::leg::LegProperties::leg_frame_parts`])
//! at its as-built length, evaluated in closed form per lane. For a chain (base joint, strut,
//! platform joint, [`crate::leg::chain`]) the leg frame decouples into the planes `{x, ry}`,
//! `{y, rx}` and the lines `z`, `rz`; in each plane the compliance is the beam's cantilever
//! compliance plus the joints' `g gᵀ / k` (`g = (l, 1)` for the base joint in `{x, ry}`,
//! `(-l, 1)` in `{y, rx}`, `(0, 1)` for the platform joint), and with the free directions `f`
//! (joints of zero stiffness) the plane's stiffness is
//!
//! ```text
//! no free direction:  C⁻¹;   one, f:  n nᵀ / (nᵀ C n), n ⊥ f;   two: 0
//! ```
//!
//! (the chain's `N (Nᵀ C N)⁻¹ Nᵀ` in one plane). The sample's factors split it as the general
//! path does: `K_L = k e_z e_zᵀ + s_b K_bending + s_j K_joints`, with `K_bending` the chain with
//! its flexures freed (less its axial term) and `K_joints` the rest; `k` is the sample's axial
//! stiffness. A given leg matrix `K_m` gives `K_L = k e_z e_zᵀ + s_b (K_m - K_m,zz e_z e_zᵀ)`.
//!
//! The geometric stiffness `K_G` ([`crate::preload`]) and the struts' small-motion mass matrix
//! ([`crate::assembled::strut_mass_matrix`]) depend on the sample's geometry, tensions, loads
//! and strut masses; they are computed lane by lane by the library's own functions on the
//! lane's as-built geometry (scalar code: their cost is paid only by models that have them).
//!
//! `M = T(c - o)ᵀ diag(m I, I_c) T(c - o) + M_struts` is full, so the eigenproblem is reduced
//! by its Cholesky factor `M = L Lᵀ`, computed per lane, and the nominal model's modal basis
//! `Y₀` (the orthonormal eigenvectors of `L₀⁻¹ K₀ L₀⁻ᵀ`):
//!
//! ```text
//! G = Y₀ᵀ L⁻¹,   A = G K Gᵀ,   A V = V Λ (batched Jacobi),   Φ = Gᵀ V
//! ```
//!
//! so that `K Φ = M Φ Λ` and `Φᵀ M Φ = I` at `o`.

use super::batch_eigen::{SymLanes, signs};
use super::lanes::{LANES, Lanes, loop6, madd, rsqrt, unroll6};
use crate::assembled::{AssemblyInput, LegScales, strut_mass_matrix};
use crate::geometry::{Geometry, LEG_COUNT};
use crate::inertia::RigidBody;
use crate::leg::joint::Rotational;
use crate::leg::{AxialStiffness, LegElastic, LegProperties, Strut};
use crate::math::{Mat6, Vec3};
use crate::model::Model;

use super::batch_model::{
    SampleLanes, SampleParameters, SoaOutput, eigenvalues_into, reduced_eigen,
};

/// A leg's elastic term, prepared for lanes.
#[derive(Debug, Clone, Copy, PartialEq)]
enum LegTerm {
    /// `k u uᵀ` only.
    Axial,
    /// A chain (module doc).
    Chain(ChainTerm),
    /// A given leg matrix at the platform point, leg frame.
    Matrix([[f64; 6]; 6]),
}

/// A beam strut's compliance coefficients (module doc of [`crate::leg::beam`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct BeamTerm {
    /// `1 / (3 E I_y)`, `1 / (2 E I_y)`, `1 / (E I_y)`.
    y: [f64; 3],
    /// The same about `x_L`.
    x: [f64; 3],
    /// `1 / (κ G A)`, 0 for Euler-Bernoulli.
    shear: f64,
    /// `1 / (G J)`.
    torsion: f64,
    /// `E A`.
    ea: f64,
}

/// A chain's elements.
#[derive(Debug, Clone, Copy, PartialEq)]
struct ChainTerm {
    beam: Option<BeamTerm>,
    base_bending: Rotational,
    base_torsion: Rotational,
    platform_bending: Rotational,
    platform_torsion: Rotational,
    has_flexure: bool,
}

impl LegTerm {
    fn of(props: &LegProperties) -> Self {
        match &props.elastic {
            LegElastic::AxialOnly => Self::Axial,
            LegElastic::Matrix { matrix, .. } => {
                let m = matrix.at_platform_point();
                Self::Matrix(std::array::from_fn(|r| std::array::from_fn(|c| m[(r, c)])))
            }
            LegElastic::Chain(chain) => Self::Chain(ChainTerm {
                beam: match chain.strut() {
                    Strut::Rigid => None,
                    Strut::Beam(b) => {
                        let e = b.youngs_modulus_pa();
                        let [ix, iy] = b.second_moments_m4();
                        let shear = match b.theory() {
                            crate::leg::beam::BeamTheory::EulerBernoulli => 0.0,
                            crate::leg::beam::BeamTheory::Timoshenko { shear_coefficient } => {
                                1.0 / (shear_coefficient * b.shear_modulus_pa() * b.area_m2())
                            }
                        };
                        Some(BeamTerm {
                            y: [1.0 / (3.0 * e * iy), 1.0 / (2.0 * e * iy), 1.0 / (e * iy)],
                            x: [1.0 / (3.0 * e * ix), 1.0 / (2.0 * e * ix), 1.0 / (e * ix)],
                            shear,
                            torsion: 1.0 / (b.shear_modulus_pa() * b.torsion_constant_m4()),
                            ea: e * b.area_m2(),
                        })
                    }
                },
                base_bending: chain.base().bending,
                base_torsion: chain.base().torsion,
                platform_bending: chain.platform().bending,
                platform_torsion: chain.platform().torsion,
                has_flexure: chain.base().has_flexure() || chain.platform().has_flexure(),
            }),
        }
    }

    /// Which leg-frame entries can be non-zero.
    fn pattern(&self) -> [[bool; 6]; 6] {
        match self {
            Self::Axial => std::array::from_fn(|r| std::array::from_fn(|c| r == 2 && c == 2)),
            Self::Matrix(m) => {
                std::array::from_fn(|r| std::array::from_fn(|c| m[r][c] != 0.0 || r == c))
            }
            Self::Chain(_) => {
                const NZ: [(usize, usize); 8] = [
                    (0, 0),
                    (0, 4),
                    (4, 0),
                    (4, 4),
                    (1, 1),
                    (1, 3),
                    (3, 1),
                    (3, 3),
                ];
                std::array::from_fn(|r| std::array::from_fn(|c| (r == c) || NZ.contains(&(r, c))))
            }
        }
    }
}

/// One plane's `(k11, k12, k22)` from its compliance `(c11, c12, c22)` and its free directions
/// (module doc).
#[inline(always)]
fn plane_stiffness(c: [f64; 3], free: &[[f64; 2]]) -> [f64; 3] {
    match free {
        [] => {
            let inv = 1.0 / (c[0] * c[2] - c[1] * c[1]);
            [c[2] * inv, -c[1] * inv, c[0] * inv]
        }
        [f] => {
            let n = [-f[1], f[0]];
            let q = n[0] * n[0] * c[0] + 2.0 * n[0] * n[1] * c[1] + n[1] * n[1] * c[2];
            let inv = 1.0 / q;
            [n[0] * n[0] * inv, n[0] * n[1] * inv, n[1] * n[1] * inv]
        }
        _ => [0.0; 3],
    }
}

impl ChainTerm {
    /// The leg-frame plane stiffnesses `[{x, ry}, {y, rx}]` and the torsion stiffness of the
    /// chain of length `l`, with its flexures (`freed = false`) or with them freed.
    #[inline(always)]
    fn planes(&self, l: f64, freed: bool) -> ([[f64; 3]; 2], f64) {
        let mut out = [[0.0; 3]; 2];
        for (plane, sign) in [(0, 1.0), (1, -1.0)] {
            let mut c = match &self.beam {
                None => [0.0; 3],
                Some(b) => {
                    let k = if plane == 0 { &b.y } else { &b.x };
                    [
                        l * l * l * k[0] + l * b.shear,
                        sign * l * l * k[1],
                        l * k[2],
                    ]
                }
            };
            let mut free = [[0.0; 2]; 2];
            let mut n = 0;
            let g_base = [sign * l, 1.0];
            for (joint, g) in [
                (self.base_bending, g_base),
                (self.platform_bending, [0.0, 1.0]),
            ] {
                match joint {
                    Rotational::Rigid => {}
                    Rotational::Spring { n_m_per_rad } if n_m_per_rad == 0.0 || freed => {
                        free[n] = g;
                        n += 1;
                    }
                    Rotational::Spring { n_m_per_rad } => {
                        let s = 1.0 / n_m_per_rad;
                        c[0] += s * g[0] * g[0];
                        c[1] += s * g[0] * g[1];
                        c[2] += s * g[1] * g[1];
                    }
                }
            }
            out[plane] = plane_stiffness(c, &free[..n]);
        }
        let mut ct = self.beam.map_or(0.0, |b| l * b.torsion);
        let mut free = false;
        for joint in [self.base_torsion, self.platform_torsion] {
            match joint {
                Rotational::Rigid => {}
                Rotational::Spring { n_m_per_rad } if n_m_per_rad == 0.0 || freed => free = true,
                Rotational::Spring { n_m_per_rad } => ct += 1.0 / n_m_per_rad,
            }
        }
        (out, if free { 0.0 } else { 1.0 / ct })
    }

    /// The leg-frame stiffness of one lane (module doc): length `l`, axial stiffness `k` (the
    /// sample's), the law's `k(l)` and the bending and joint factors.
    #[inline(always)]
    fn leg_frame(&self, l: f64, k: f64, k_law: f64, sb: f64, sj: f64) -> [[f64; 6]; 6] {
        let (full, full_t) = self.planes(l, false);
        let (freed, freed_t) = if !self.has_flexure {
            (full, full_t)
        } else if self.beam.is_none() {
            // A rigid strut freed of its flexures is the axial leg exactly.
            ([[0.0; 3]; 2], 0.0)
        } else {
            self.planes(l, true)
        };
        let mix = |f: f64, r: f64| sb * r + sj * (f - r);
        let mut m = [[0.0; 6]; 6];
        let [a, b] =
            [0, 1].map(|p| std::array::from_fn::<f64, 3, _>(|e| mix(full[p][e], freed[p][e])));
        m[0][0] = a[0];
        m[0][4] = a[1];
        m[4][0] = a[1];
        m[4][4] = a[2];
        m[1][1] = b[0];
        m[1][3] = b[1];
        m[3][1] = b[1];
        m[3][3] = b[2];
        m[5][5] = mix(full_t, freed_t);
        // The chain's axial entry is E A / l for a beam and k(l) for a rigid strut; its
        // difference from the law is part of the bending term.
        let chain_zz = self.beam.map_or(k_law, |b| b.ea / l);
        m[2][2] = k + sb * (chain_zz - k_law);
        m
    }
}

/// The terms of a model the fast path adds to the axial one.
#[derive(Debug, Clone)]
pub struct FullTerms {
    terms: [LegTerm; LEG_COUNT],
    patterns: [[[bool; 6]; 6]; LEG_COUNT],
    legs: [LegProperties; LEG_COUNT],
    gravity_m_per_s2: Vec3,
    reference_m: [f64; 3],
    /// Whether every lane needs the scalar step (gravity or strut masses); otherwise only the
    /// lanes whose sample has a preload.
    scalar_terms: bool,
    /// The nominal model's modal basis `Y₀` (columns).
    pub(super) y0: [[f64; 6]; 6],
}

impl FullTerms {
    /// The terms of `model` and its nominal modal basis (`None` when `M` or `L₀⁻¹ K₀ L₀⁻ᵀ` is
    /// degenerate).
    pub fn new(model: &Model) -> Option<Self> {
        let a = model.assembled();
        let l0 = a.mass.cholesky()?.l();
        let l0_inv = l0.try_inverse()?;
        let a0 = l0_inv * a.stiffness * l0_inv.transpose();
        let eigen = nalgebra::SymmetricEigen::new((a0 + a0.transpose()) * 0.5);
        let mut order: Vec<usize> = (0..6).collect();
        order.sort_by(|&x, &y| eigen.eigenvalues[x].total_cmp(&eigen.eigenvalues[y]));
        let terms = model.legs.map(|p| LegTerm::of(&p));
        Some(Self {
            terms,
            patterns: terms.map(|t| t.pattern()),
            legs: model.legs,
            gravity_m_per_s2: model.gravity_m_per_s2,
            reference_m: model.reference_m.into(),
            scalar_terms: model.gravity_m_per_s2 != Vec3::zeros() || model.has_strut_mass(),
            y0: std::array::from_fn(|r| std::array::from_fn(|c| eigen.eigenvectors[(r, order[c])])),
        })
    }
}

/// One sample's leg properties and factors, as both paths build its model: each leg keeps its
/// model with the sample's axial stiffness (an axial leg's given directly, another's by a
/// factor on its axial term), bending and joint factors, preload and scaled strut mass.
pub fn sample_legs(
    legs: &[LegProperties; LEG_COUNT],
    s: &SampleParameters,
    lengths_m: &[f64; LEG_COUNT],
) -> ([LegProperties; LEG_COUNT], LegScales) {
    let mut props = *legs;
    let mut scales = LegScales {
        bending: s.bending_scale,
        joints: s.joint_scale,
        ..LegScales::default()
    };
    for (i, p) in props.iter_mut().enumerate() {
        let k = s.leg_stiffness_n_per_m[i];
        match &p.elastic {
            LegElastic::AxialOnly => {
                p.axial = AxialStiffness::Direct {
                    stiffness_n_per_m: k,
                }
            }
            LegElastic::Matrix { matrix, .. } => {
                scales.axial[i] = k / matrix.axial_stiffness_n_per_m();
            }
            LegElastic::Chain(_) => {
                scales.axial[i] = k / p.axial.stiffness_n_per_m(lengths_m[i]);
            }
        }
        p.preload_n = s.preload_n[i];
        p.strut = p.strut.scaled(s.strut_mass_scale[i]);
    }
    (props, scales)
}

/// The platform of a sample.
pub fn sample_platform(s: &SampleParameters) -> RigidBody {
    RigidBody {
        mass_kg: s.mass_kg,
        inertia_kg_m2: crate::math::symmetric3(&s.inertia_kg_m2),
        center_of_mass_m: Vec3::from(s.center_of_mass_m),
    }
}

/// A lane's geometric stiffness and struts' mass matrix at `o`, by the library's functions on
/// the lane's as-built geometry (`None`: the points do not make a geometry).
fn scalar_terms(
    full: &FullTerms,
    s: &SampleParameters,
    legs: &[[f64; 3]; LEG_COUNT],
) -> Option<(Mat6, Mat6)> {
    let platform_points = s.platform_points_m.map(Vec3::from);
    let base = std::array::from_fn(|i| platform_points[i] - Vec3::from(legs[i]));
    let geometry = Geometry::try_from_points(base, platform_points).ok()?;
    let lengths = geometry.legs().map(|l| l.length_m);
    let (props, scales) = sample_legs(&full.legs, s, &lengths);
    let platform = sample_platform(s);
    let input = AssemblyInput {
        geometry: &geometry,
        legs: &props,
        platform: &platform,
        reference_m: Vec3::from(full.reference_m),
        gravity_m_per_s2: full.gravity_m_per_s2,
        scales,
    };
    let (geometric, _) = crate::assembled::geometric_stiffness_of(&input);
    let o = Vec3::from(full.reference_m);
    Some((geometric, strut_mass_matrix(&geometry, &props, &o)))
}

/// `K` at `o` of one batch: the legs' elastic terms (module doc); `legs` are the assembled leg
/// vectors, `samples` the samples (their platform points, axial stiffnesses, bending and joint
/// factors).
#[inline(always)]
pub(super) fn elastic_stiffness<const FMA: bool>(
    full: &FullTerms,
    legs: &[[Lanes; 3]; 6],
    samples: &SampleLanes,
) -> SymLanes {
    let (platform, k) = (&samples.platform, &samples.stiffness);
    let o = full.reference_m;
    let mut out = [[[0.0; LANES]; 6]; 6];
    // w[d][a][lane] (module doc) and the lane's leg-frame matrix, for one leg at a time: every
    // leg writes the same entries of w (its block [3..6][0..3] stays zero), and the entries of
    // its own pattern of the leg-frame matrix, the only ones it reads.
    let mut w = [[[0.0; LANES]; 6]; 6];
    let mut kl = [[[0.0; LANES]; 6]; 6];
    loop6!(i => {
        let leg = &legs[i];
        let p = &platform[i];
        let term = &full.terms[i];
        let pattern = &full.patterns[i];
        for l in 0..LANES {
            let (lx, ly, lz) = (leg[0][l], leg[1][l], leg[2][l]);
            let len2 = madd::<FMA>(lx, lx, madd::<FMA>(ly, ly, lz * lz));
            let inv = rsqrt(len2);
            let length = len2 * inv;
            let u = [lx * inv, ly * inv, lz * inv];
            // y ∝ e_z × u = (-u_y, u_x, 0), e_y when u is along e_z (geometry::leg_frame).
            let h2 = madd::<FMA>(u[0], u[0], u[1] * u[1]);
            let vertical = h2 <= 1e-24;
            let hinv = rsqrt(if vertical { 1.0 } else { h2 });
            let y = if vertical {
                [0.0, 1.0, 0.0]
            } else {
                [-u[1] * hinv, u[0] * hinv, 0.0]
            };
            let x = [
                madd::<FMA>(y[1], u[2], -(y[2] * u[1])),
                madd::<FMA>(y[2], u[0], -(y[0] * u[2])),
                madd::<FMA>(y[0], u[1], -(y[1] * u[0])),
            ];
            let r = [p[0][l] - o[0], p[1][l] - o[1], p[2][l] - o[2]];
            for (d, a) in [x, y, u].iter().enumerate() {
                let m = [
                    madd::<FMA>(r[1], a[2], -(r[2] * a[1])),
                    madd::<FMA>(r[2], a[0], -(r[0] * a[2])),
                    madd::<FMA>(r[0], a[1], -(r[1] * a[0])),
                ];
                for c in 0..3 {
                    w[d][c][l] = a[c];
                    w[d][3 + c][l] = m[c];
                    w[d + 3][3 + c][l] = a[c];
                }
            }
            let m = match term {
                LegTerm::Axial => {
                    let mut m = [[0.0; 6]; 6];
                    m[2][2] = k[i][l];
                    m
                }
                LegTerm::Chain(c) => c.leg_frame(
                    length,
                    k[i][l],
                    full.legs[i].axial.stiffness_n_per_m(length),
                    samples.bending[i][l],
                    samples.joints[i][l],
                ),
                LegTerm::Matrix(full) => {
                    let sb = samples.bending[i][l];
                    let mut m = [[0.0; 6]; 6];
                    for r in 0..6 {
                        for c in 0..6 {
                            m[r][c] = sb * full[r][c];
                        }
                    }
                    m[2][2] = k[i][l];
                    m
                }
            };
            // Only the pattern's entries are read below.
            for r in 0..6 {
                for c in 0..6 {
                    if pattern[r][c] {
                        kl[r][c][l] = m[r][c];
                    }
                }
            }
        }
        // h_e = Σ_d K_L[d][e] w_d, then K += Σ_e h_e w_eᵀ (upper triangle).
        loop6!(e => {
            if pattern.iter().any(|row| row[e]) {
                let mut h = [[0.0; LANES]; 6];
                unroll6!(d => {
                    if pattern[d][e] {
                        unroll6!(a => {
                            for l in 0..LANES {
                                h[a][l] = madd::<FMA>(kl[d][e][l], w[d][a][l], h[a][l]);
                            }
                        });
                    }
                });
                unroll6!(a => {
                    unroll6!(b => {
                        if b >= a {
                            for l in 0..LANES {
                                out[a][b][l] = madd::<FMA>(h[a][l], w[e][b][l], out[a][b][l]);
                            }
                        }
                    });
                });
            }
        });
    });
    out
}

/// Adds each lane's geometric stiffness to `k` and returns the struts' mass matrices (zero in
/// a lane without either term; none when no lane has one); a lane whose points make no
/// geometry is flagged.
pub(super) fn add_scalar_terms(
    full: &FullTerms,
    samples: &SampleLanes,
    legs: &[[Lanes; 3]; 6],
    k: &mut SymLanes,
    ok: &mut [bool; LANES],
) -> Option<SymLanes> {
    let needed = |l: usize| full.scalar_terms || samples.preload.iter().any(|t| t[l] != 0.0);
    if !(0..LANES).any(|l| ok[l] && needed(l)) {
        return None;
    }
    let mut strut = [[[0.0; LANES]; 6]; 6];
    for l in 0..LANES {
        if !ok[l] || !needed(l) {
            continue;
        }
        let lane_legs = std::array::from_fn(|i| std::array::from_fn(|c| legs[i][c][l]));
        match scalar_terms(full, &samples.lane(l), &lane_legs) {
            Some((g, m)) => {
                for r in 0..6 {
                    for c in 0..6 {
                        k[r][c][l] += g[(r, c)];
                        strut[r][c][l] = m[(r, c)];
                    }
                }
            }
            None => ok[l] = false,
        }
    }
    Some(strut)
}

/// `G = Y₀ᵀ L⁻¹` per lane, with `L Lᵀ = M`, `M` the platform's mass matrix at `o` plus
/// `strut` (none: massless struts in every lane).
#[inline(always)]
pub(super) fn reduction<const FMA: bool>(
    full: &FullTerms,
    mass: &Lanes,
    inertia: &[Lanes; 6],
    com: &[Lanes; 3],
    strut: Option<&SymLanes>,
) -> SymLanes {
    let o = full.reference_m;
    let mut m = [[[0.0; LANES]; 6]; 6];
    for l in 0..LANES {
        // T(r)ᵀ diag(m I, I_c) T(r), r = c - o: [[m I, -m[r]×], [m[r]×, I_c - m [r]×²]].
        let mm = mass[l];
        let r = [com[0][l] - o[0], com[1][l] - o[1], com[2][l] - o[2]];
        let s = [[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]];
        let [ixx, iyy, izz, ixy, ixz, iyz] = std::array::from_fn(|n| inertia[n][l]);
        let ic = [[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]];
        for a in 0..3 {
            m[a][a][l] = mm;
            for b in 0..3 {
                m[a][3 + b][l] = -mm * s[a][b];
                m[3 + a][b][l] = mm * s[a][b];
                // -(S S)[a][b] = Σ_k S[k][a] S[k][b] (S antisymmetric).
                let mut ss = 0.0;
                for kk in 0..3 {
                    ss = madd::<FMA>(s[kk][a], s[kk][b], ss);
                }
                m[3 + a][3 + b][l] = madd::<FMA>(mm, ss, ic[a][b]);
            }
        }
        if let Some(strut) = strut {
            for a in 0..6 {
                for b in 0..6 {
                    m[a][b][l] += strut[a][b][l];
                }
            }
        }
    }
    // Cholesky, lower: L[j][j] = √d, L[i][j] = (M[i][j] - Σ L[i][k] L[j][k]) / L[j][j].
    let mut lo = [[[0.0; LANES]; 6]; 6];
    let mut inv_diag = [[0.0; LANES]; 6];
    loop6!(j => {
        for l in 0..LANES {
            let mut d = m[j][j][l];
            for kk in 0..j {
                d = madd::<FMA>(-lo[j][kk][l], lo[j][kk][l], d);
            }
            let inv = rsqrt(d);
            inv_diag[j][l] = inv;
            lo[j][j][l] = d * inv;
        }
        unroll6!(i => {
            if i > j {
                for l in 0..LANES {
                    let mut v = m[i][j][l];
                    for kk in 0..j {
                        v = madd::<FMA>(-lo[i][kk][l], lo[j][kk][l], v);
                    }
                    lo[i][j][l] = v * inv_diag[j][l];
                }
            }
        });
    });
    // L⁻¹, lower: X[i][i] = 1 / L[i][i], X[i][j] = -(Σ_{k=j}^{i-1} L[i][k] X[k][j]) / L[i][i].
    let mut x = [[[0.0; LANES]; 6]; 6];
    loop6!(i => {
        x[i][i] = inv_diag[i];
        unroll6!(j => {
            if j < i {
                for l in 0..LANES {
                    let mut v = 0.0;
                    for kk in j..i {
                        v = madd::<FMA>(lo[i][kk][l], x[kk][j][l], v);
                    }
                    x[i][j][l] = -v * inv_diag[i][l];
                }
            }
        });
    });
    // G[j][a] = Σ_{b ≥ a} Y₀[b][j] X[b][a].
    let y0 = &full.y0;
    let mut g = [[[0.0; LANES]; 6]; 6];
    loop6!(j => {
        unroll6!(a => {
            for l in 0..LANES {
                let mut v = 0.0;
                for b in a..6 {
                    v = madd::<FMA>(y0[b][j], x[b][a][l], v);
                }
                g[j][a][l] = v;
            }
        });
    });
    g
}

/// The eigen-solve of `K` with the reduction `G` (module doc) into `out`: eigenvalues
/// ascending (their order), frequencies, convergence and, when `shapes`, the shapes `Φ = Gᵀ V`
/// at `o` and their signs.
#[inline(always)]
pub(super) fn solve_reduced<const FMA: bool>(
    k: &SymLanes,
    g: &SymLanes,
    shapes: bool,
    out: &mut SoaOutput,
) {
    let (amat, v, converged) = reduced_eigen::<FMA>(g, k, shapes);
    out.converged = converged;
    eigenvalues_into(&amat, out);
    if !shapes {
        return;
    }
    loop6!(mode => {
        unroll6!(a => {
            let mut phi = [0.0; LANES];
            unroll6!(j => {
                for l in 0..LANES {
                    phi[l] = madd::<FMA>(g[j][a][l], v[j][mode][l], phi[l]);
                }
            });
            out.shapes[a][mode] = phi;
        });
    });
    out.sign = signs(&out.shapes);
}
