//! The model of one sample, solved [`LANES`] samples at a time: as-built parts → assembled
//! pose → `K`, `M` → all six frequencies and mass-normalised mode shapes.
//!
//! # Equations
//!
//! For each lane (sample), with the legs `L_i` from [`super::kinematics`], `u_i = L_i / |L_i|`,
//! the centre of mass `c`, mass `m`, inertia `I_c` about `c` and leg stiffnesses `k_i`:
//!
//! ```text
//! K_c = Σᵢ kᵢ Jᵢᵀ Jᵢ,  Jᵢ = [uᵢᵀ, ((pᵢ - c) × uᵢ)ᵀ]     K at the centre of mass (Eq. 27)
//! M_c = diag(m I₃, I_c) = D Dᵀ,  D = diag(√m I₃, L_c),  L_c L_cᵀ = I_c       M there (Eq. 8)
//! ```
//!
//! `K` and `M` at the reference point `o` are the congruences `K_o = Tᵀ K_c T`,
//! `M_o = Tᵀ M_c T` with `T = T(c - o)` ([`crate::math::transport`]), which have the same
//! eigenvalues; taking them at `c` makes `M` block-diagonal, so its Cholesky factor is `D` in
//! closed form. With `Y₀` the orthonormal eigenvectors of the nominal model's
//! `D₀⁻¹ K₀ D₀⁻ᵀ`, and `G = Y₀ᵀ D⁻¹`:
//!
//! ```text
//! A = G K_c Gᵀ,   A V = V Λ  (batched Jacobi, super::batch_eigen),   Φ_c = Gᵀ V,
//! Φ_o = T(o - c) Φ_c,   f_j = sqrt(λ_j) / 2π
//! ```
//!
//! so that `K_o Φ_o = M_o Φ_o Λ` and `Φ_oᵀ M_o Φ_o = I` (mass-normalised). `A` equals `Λ₀` for
//! the nominal parts and is nearly diagonal for toleranced ones, which is what makes Jacobi
//! converge in about three sweeps.
//!
//! A sample is reported as failed (never dropped) when its parts do not assemble, when `K` is
//! singular (`λ_min ≤` [`crate::stiffness::SINGULAR_TOLERANCE`] `· λ_max`) or when the
//! eigen-solver did not converge.

use super::batch_eigen::{SymLanes, ascending, jacobi, signs, unpack_vectors};
use super::full::{FullTerms, add_scalar_terms, elastic_stiffness, reduction, solve_reduced};
use super::kinematics::{FK_TOLERANCE, KinematicsInput, assemble};
use super::lanes::{Backend, LANES, Lanes, dispatch, madd, rsqrt, unroll6};
use crate::geometry::LEG_COUNT;
use crate::leg::jacobian_row;
use crate::math::{Mat6, Vec3};
use crate::model::{Base, Model};
use crate::stiffness::SINGULAR_TOLERANCE;

/// One sample's physical parameters, as the fast path takes them. Lengths in m, stiffness in
/// N/m, mass in kg, inertia in kg m², all in the platform frame `{P}`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleParameters {
    /// As-built base points `b_i` (base body; equal to `{P}` at the nominal assembly).
    pub base_points_m: [[f64; 3]; LEG_COUNT],
    /// As-built platform points `p_i`.
    pub platform_points_m: [[f64; 3]; LEG_COUNT],
    /// As-built leg lengths between attachment points.
    pub leg_lengths_m: [f64; LEG_COUNT],
    /// Axial leg stiffnesses.
    pub leg_stiffness_n_per_m: [f64; LEG_COUNT],
    /// Platform mass.
    pub mass_kg: f64,
    /// Inertia tensor about the centre of mass, `[xx, yy, zz, xy, xz, yz]`.
    pub inertia_kg_m2: [f64; 6],
    /// Centre of mass.
    pub center_of_mass_m: [f64; 3],
    /// Factor on each leg's bending term (1 nominal; general path only).
    pub bending_scale: [f64; LEG_COUNT],
    /// Factor on each leg's flexure-joint term (1 nominal; general path only).
    pub joint_scale: [f64; LEG_COUNT],
    /// Factor on each strut's mass and inertia (1 nominal; general path only).
    pub strut_mass_scale: [f64; LEG_COUNT],
    /// Each leg's preload (N; general path only).
    pub preload_n: [f64; LEG_COUNT],
}

/// Why the fast path could not solve a sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SolveFailure {
    /// No assembled pose: the legs cannot reach their attachment points.
    Unassembled {
        /// The leg-length residual where the iteration stopped (m).
        residual_m: f64,
    },
    /// The stiffness leaves a motion (nearly) unrestrained.
    Singular {
        /// `λ_min / λ_max`.
        ratio: f64,
    },
    /// The eigen-solver did not converge in its sweep limit.
    NotConverged,
}

/// One sample's solution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SampleSolution {
    /// Eigenvalues `λ_j = ω_j²` ((rad/s)²), ascending.
    pub eigenvalues: [f64; 6],
    /// Natural frequencies (Hz), ascending.
    pub frequencies_hz: [f64; 6],
    /// Mass-normalised mode shapes at the reference point: `shapes[j]` is mode `j`'s twist
    /// `[x, y, z, rx, ry, rz]`.
    pub shapes: [[f64; 6]; 6],
    /// `Ok` or why the sample failed (the numbers above are then meaningless).
    pub status: Result<(), SolveFailure>,
}

/// Why a model has no fast path.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FastModelError {
    /// The fast path solves the platform on a fixed base (a free base's Monte Carlo runs on the
    /// general path, [`crate::uncertainty::general`], assembled by [`Assembler`]).
    #[error(
        "the fast path solves the fixed-base (6 DOF) model, not base.kind = \"free\" (its Monte Carlo solves the whole model on the general path)"
    )]
    FreeBase,
    /// The nominal model cannot be prepared (singular leg Jacobian or mass matrix).
    #[error("the nominal model is degenerate: {0}")]
    Degenerate(&'static str),
}

/// The as-built assembly of a validated model, fixed or free base: its nominal parameters and
/// the nominal leg Jacobian's inverse, for [`super::kinematics`]. It solves no modes: a free
/// base's samples are assembled here and solved as the whole model
/// ([`crate::uncertainty::general`]).
#[derive(Debug, Clone)]
pub struct Assembler {
    nominal: SampleParameters,
    j0_inv: [[f64; 6]; 6],
    assembly_tolerance_m: f64,
}

/// One sample assembled ([`Assembler::assemble_lanes`]): its leg vectors and the base body's
/// placement `b_i(x) = R b_i + s` in `{P}` ([`super::kinematics`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Assembled {
    /// Leg vectors `p_i - b_i(x)` at the assembled pose (m, `{P}`).
    pub legs: [[f64; 3]; LEG_COUNT],
    /// The base's rotation `R` (row-major).
    pub base_rotation: [[f64; 3]; 3],
    /// The base's translation `s` (m).
    pub base_translation_m: [f64; 3],
}

impl Assembler {
    /// The assembly of `model` (its base may be free).
    pub fn try_new(model: &Model) -> Result<Self, FastModelError> {
        let legs = model.geometry.legs();
        let body = &model.platform;
        let i = &body.inertia_kg_m2;
        let nominal = SampleParameters {
            base_points_m: legs.map(|l| l.base_point_m.into()),
            platform_points_m: legs.map(|l| l.platform_point_m.into()),
            leg_lengths_m: legs.map(|l| l.length_m),
            leg_stiffness_n_per_m: model.axial_stiffnesses_n_per_m(),
            mass_kg: body.mass_kg,
            inertia_kg_m2: [
                i[(0, 0)],
                i[(1, 1)],
                i[(2, 2)],
                i[(0, 1)],
                i[(0, 2)],
                i[(1, 2)],
            ],
            center_of_mass_m: body.center_of_mass_m.into(),
            bending_scale: [1.0; LEG_COUNT],
            joint_scale: [1.0; LEG_COUNT],
            strut_mass_scale: [1.0; LEG_COUNT],
            preload_n: model.legs.map(|l| l.preload_n),
        };
        let j0 = Mat6::from_fn(|r, c| jacobian_row(&legs[r], &Vec3::zeros())[c]);
        let j0_inv = j0
            .try_inverse()
            .ok_or(FastModelError::Degenerate("singular leg Jacobian"))?;
        Ok(Self {
            nominal,
            j0_inv: std::array::from_fn(|r| std::array::from_fn(|c| j0_inv[(r, c)])),
            assembly_tolerance_m: FK_TOLERANCE
                * model
                    .geometry
                    .length_scale_m(&Vec3::zeros())
                    .max(f64::MIN_POSITIVE),
        })
    }

    /// The nominal parameters.
    pub fn nominal(&self) -> &SampleParameters {
        &self.nominal
    }

    /// Assembles up to [`LANES`] samples (`None`: an idle lane, the nominal parts): each
    /// lane's leg vectors and base placement at its assembled pose, or why it does not
    /// assemble. The general path ([`crate::uncertainty`]) builds its as-built model on them.
    pub fn assemble_lanes(
        &self,
        samples: [Option<&SampleParameters>; LANES],
    ) -> [Result<Assembled, SolveFailure>; LANES] {
        let soa = SampleLanes::from_lanes(samples, &self.nominal);
        let fk = assemble::<false>(
            KinematicsInput {
                platform_points: &soa.platform,
                base_points: &soa.base,
                lengths: &soa.lengths,
            },
            &self.j0_inv,
            self.assembly_tolerance_m,
        );
        std::array::from_fn(|l| {
            if fk.converged[l] {
                Ok(Assembled {
                    legs: std::array::from_fn(|i| std::array::from_fn(|k| fk.legs[i][k][l])),
                    base_rotation: std::array::from_fn(|r| {
                        std::array::from_fn(|c| fk.rotation[r][c][l])
                    }),
                    base_translation_m: std::array::from_fn(|k| fk.translation[k][l]),
                })
            } else {
                Err(SolveFailure::Unassembled {
                    residual_m: fk.residual_m[l],
                })
            }
        })
    }
}

/// A validated fixed-base model prepared for the fast path: its assembly ([`Assembler`]) and
/// the nominal modal basis `Y₀`.
#[derive(Debug, Clone)]
pub struct FastModel {
    assembler: Assembler,
    reference_m: [f64; 3],
    y0: [[f64; 6]; 6],
    backend: Backend,
    /// The terms beyond the axial legs ([`super::full`]), for a model that has any.
    full: Option<Box<FullTerms>>,
}

impl FastModel {
    /// Prepares a fixed-base model.
    pub fn try_new(model: &Model) -> Result<Self, FastModelError> {
        if let Base::Free(_) = model.base {
            return Err(FastModelError::FreeBase);
        }
        let assembler = Assembler::try_new(model)?;
        let legs = model.geometry.legs();
        let k = assembler.nominal.leg_stiffness_n_per_m;
        let body = &model.platform;
        // A₀ = D₀⁻¹ K_c D₀⁻ᵀ, K at the centre of mass.
        let c = body.center_of_mass_m;
        let kc: Mat6 = legs
            .iter()
            .zip(&k)
            .map(|(leg, &k)| {
                let j = jacobian_row(leg, &c);
                k * j * j.transpose()
            })
            .sum();
        let lc = body
            .inertia_kg_m2
            .cholesky()
            .ok_or(FastModelError::Degenerate("inertia not positive definite"))?
            .l();
        let mut d = Mat6::zeros();
        d.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(nalgebra::Matrix3::identity() * body.mass_kg.sqrt()));
        d.fixed_view_mut::<3, 3>(3, 3).copy_from(&lc);
        let d_inv = d
            .try_inverse()
            .ok_or(FastModelError::Degenerate("singular mass matrix"))?;
        let a0 = d_inv * kc * d_inv.transpose();
        let a0 = (a0 + a0.transpose()) * 0.5;
        let eigen = nalgebra::SymmetricEigen::new(a0);
        let mut order: Vec<usize> = (0..6).collect();
        order.sort_by(|&a, &b| eigen.eigenvalues[a].total_cmp(&eigen.eigenvalues[b]));
        let y0 =
            std::array::from_fn(|r| std::array::from_fn(|col| eigen.eigenvectors[(r, order[col])]));
        Ok(Self {
            assembler,
            reference_m: model.reference_m.into(),
            y0,
            backend: Backend::detect(),
            full: if model.is_axial_only() {
                None
            } else {
                Some(Box::new(FullTerms::new(model).ok_or(
                    FastModelError::Degenerate("mass matrix not positive definite"),
                )?))
            },
        })
    }

    /// The same model on the full kernel ([`super::full`]) even when its nominal model is the
    /// paper's: for samples that have terms the nominal model lacks (a preload tolerance on
    /// unloaded legs).
    pub fn with_full_kernel(mut self, model: &Model) -> Result<Self, FastModelError> {
        if self.full.is_none() {
            self.full = Some(Box::new(FullTerms::new(model).ok_or(
                FastModelError::Degenerate("mass matrix not positive definite"),
            )?));
        }
        Ok(self)
    }

    /// Whether the batches solve the whole model's terms ([`super::full`]) rather than the
    /// axial legs' alone (the model has terms beyond them).
    pub fn is_full(&self) -> bool {
        self.full.is_some()
    }

    /// The nominal parameters.
    pub fn nominal(&self) -> &SampleParameters {
        &self.assembler.nominal
    }

    /// The model's assembly (the kinematics the batches start with).
    pub fn assembler(&self) -> &Assembler {
        &self.assembler
    }

    /// The reference point where the mode shapes are expressed (m, `{P}`).
    pub fn reference_m(&self) -> [f64; 3] {
        self.reference_m
    }

    /// The instruction set the batches run with.
    pub fn backend(&self) -> Backend {
        self.backend
    }

    /// The same model running on another backend (one this CPU lacks falls back to
    /// [`Backend::Portable`]).
    pub fn with_backend(mut self, backend: Backend) -> Self {
        self.backend = if backend.is_supported() {
            backend
        } else {
            Backend::Portable
        };
        self
    }

    /// Solves up to [`LANES`] samples; `out` receives one solution per sample. Unused lanes
    /// run the nominal model.
    pub fn solve_batch(&self, samples: &[SampleParameters], out: &mut [SampleSolution]) {
        assert!(
            samples.len() <= LANES && out.len() == samples.len(),
            "a batch holds at most {LANES} samples, one solution each"
        );
        let lanes = std::array::from_fn(|l| samples.get(l));
        let Batch(result) = self.solve_lanes(lanes);
        for (l, o) in out.iter_mut().enumerate() {
            *o = result.lane(l);
        }
    }

    /// Solves one batch given lane by lane (`None`: an idle lane, running the nominal model),
    /// keeping the results in lanes: unpack only what is needed ([`Batch`]).
    pub fn solve_lanes(&self, samples: [Option<&SampleParameters>; LANES]) -> Batch {
        self.run_lanes(samples, true)
    }

    /// [`Self::solve_lanes`] without the mode shapes (NaN in [`Batch::solution`]): the
    /// eigenvectors are neither accumulated nor transformed, and the frequencies and statuses
    /// are those of [`Self::solve_lanes`] bit for bit (Jacobi's rotations of `A` do not depend
    /// on `V`). The Monte Carlo's statistics need nothing else.
    pub fn frequencies_lanes(&self, samples: [Option<&SampleParameters>; LANES]) -> Batch {
        self.run_lanes(samples, false)
    }

    fn run_lanes(&self, samples: [Option<&SampleParameters>; LANES], shapes: bool) -> Batch {
        self.run(
            &SampleLanes::from_lanes(samples, &self.assembler.nominal),
            shapes,
        )
    }

    /// [`Self::solve_lanes`] of the samples in `x`, one per lane (an idle lane should hold
    /// the nominal parts, [`Self::nominal`], so that it does not slow the batch down).
    pub fn solve_of(&self, x: &SampleLanes) -> Batch {
        self.run(x, true)
    }

    /// [`Self::frequencies_lanes`] of the samples in `x` ([`Self::solve_of`]).
    pub fn frequencies_of(&self, x: &SampleLanes) -> Batch {
        self.run(x, false)
    }

    fn run(&self, x: &SampleLanes, shapes: bool) -> Batch {
        let mut result = SoaOutput::default();
        match &self.full {
            None => solve_dispatch(self.backend, self, x, shapes, &mut result),
            Some(full) => solve_full_dispatch(self.backend, self, full, x, shapes, &mut result),
        }
        Batch(result)
    }

    /// Solves one sample (a batch with seven idle lanes: use [`Self::solve_batch`] for speed).
    pub fn solve(&self, sample: &SampleParameters) -> SampleSolution {
        let mut out = [EMPTY_SOLUTION];
        self.solve_batch(std::slice::from_ref(sample), &mut out);
        out[0]
    }
}

/// The solutions of one batch, still in lanes.
#[derive(Debug, Clone, Copy)]
pub struct Batch(SoaOutput);

impl Batch {
    /// Lane `l`'s frequencies (Hz, ascending).
    pub fn frequencies_hz(&self, l: usize) -> [f64; 6] {
        std::array::from_fn(|j| self.0.frequencies_hz[j][l])
    }

    /// Lane `l`'s status.
    pub fn status(&self, l: usize) -> Result<(), SolveFailure> {
        self.0.status(l)
    }

    /// Lane `l`'s whole solution (frequencies, eigenvalues, mode shapes, status).
    pub fn solution(&self, l: usize) -> SampleSolution {
        self.0.lane(l)
    }
}

/// A placeholder solution (all zero, status `NotConverged`) for buffers.
pub const EMPTY_SOLUTION: SampleSolution = SampleSolution {
    eigenvalues: [0.0; 6],
    frequencies_hz: [0.0; 6],
    shapes: [[0.0; 6]; 6],
    status: Err(SolveFailure::NotConverged),
};

/// [`LANES`] samples' parameters side by side (structure of arrays, `[..][lane]`): what the
/// kernels read, and what [`crate::uncertainty::Sampler::draw_lanes`] writes directly, so that
/// no sample is laid out one by one on the Monte Carlo's path. Field `f` of lane `l` is field
/// `f` of that lane's [`SampleParameters`] ([`Self::set_lane`], [`Self::lane`]).
#[derive(Debug, Clone, Copy)]
pub struct SampleLanes {
    /// As-built base points, `[leg][axis][lane]` (m).
    pub base: [[Lanes; 3]; 6],
    /// As-built platform points, `[leg][axis][lane]` (m).
    pub platform: [[Lanes; 3]; 6],
    /// As-built leg lengths (m).
    pub lengths: [Lanes; 6],
    /// Axial leg stiffnesses (N/m).
    pub stiffness: [Lanes; 6],
    /// Platform mass (kg).
    pub mass: Lanes,
    /// Inertia about the centre of mass, `[xx, yy, zz, xy, xz, yz]` (kg m²).
    pub inertia: [Lanes; 6],
    /// Centre of mass (m).
    pub com: [Lanes; 3],
    /// Each leg's bending factor.
    pub bending: [Lanes; 6],
    /// Each leg's joint factor.
    pub joints: [Lanes; 6],
    /// Each strut's mass factor.
    pub strut_mass_scale: [Lanes; 6],
    /// Each leg's preload (N).
    pub preload: [Lanes; 6],
}

impl SampleLanes {
    /// Every lane holding `s`.
    pub fn splat(s: &SampleParameters) -> Self {
        let row = |v: &[f64; LEG_COUNT]| v.map(|x| [x; LANES]);
        let points = |p: &[[f64; 3]; LEG_COUNT]| p.map(|q| q.map(|x| [x; LANES]));
        Self {
            base: points(&s.base_points_m),
            platform: points(&s.platform_points_m),
            lengths: row(&s.leg_lengths_m),
            stiffness: row(&s.leg_stiffness_n_per_m),
            mass: [s.mass_kg; LANES],
            inertia: s.inertia_kg_m2.map(|x| [x; LANES]),
            com: s.center_of_mass_m.map(|x| [x; LANES]),
            bending: row(&s.bending_scale),
            joints: row(&s.joint_scale),
            strut_mass_scale: row(&s.strut_mass_scale),
            preload: row(&s.preload_n),
        }
    }

    /// Lanes `l` given by `samples[l]`, or `idle` where it is `None`.
    pub fn from_lanes(
        samples: [Option<&SampleParameters>; LANES],
        idle: &SampleParameters,
    ) -> Self {
        let mut x = Self::splat(idle);
        for (l, s) in samples.iter().enumerate() {
            if let Some(s) = s {
                x.set_lane(l, s);
            }
        }
        x
    }

    /// Puts `s` into lane `l`.
    pub fn set_lane(&mut self, l: usize, s: &SampleParameters) {
        for i in 0..LEG_COUNT {
            for k in 0..3 {
                self.base[i][k][l] = s.base_points_m[i][k];
                self.platform[i][k][l] = s.platform_points_m[i][k];
            }
            self.lengths[i][l] = s.leg_lengths_m[i];
            self.stiffness[i][l] = s.leg_stiffness_n_per_m[i];
            self.bending[i][l] = s.bending_scale[i];
            self.joints[i][l] = s.joint_scale[i];
            self.strut_mass_scale[i][l] = s.strut_mass_scale[i];
            self.preload[i][l] = s.preload_n[i];
        }
        self.mass[l] = s.mass_kg;
        for k in 0..6 {
            self.inertia[k][l] = s.inertia_kg_m2[k];
        }
        for k in 0..3 {
            self.com[k][l] = s.center_of_mass_m[k];
        }
    }

    /// Lane `l`'s parameters.
    pub fn lane(&self, l: usize) -> SampleParameters {
        let row = |v: &[Lanes; LEG_COUNT]| v.map(|x| x[l]);
        SampleParameters {
            base_points_m: self.base.map(|p| p.map(|x| x[l])),
            platform_points_m: self.platform.map(|p| p.map(|x| x[l])),
            leg_lengths_m: row(&self.lengths),
            leg_stiffness_n_per_m: row(&self.stiffness),
            mass_kg: self.mass[l],
            inertia_kg_m2: self.inertia.map(|x| x[l]),
            center_of_mass_m: self.com.map(|x| x[l]),
            bending_scale: row(&self.bending),
            joint_scale: row(&self.joints),
            strut_mass_scale: row(&self.strut_mass_scale),
            preload_n: row(&self.preload),
        }
    }
}

/// A batch's outputs, structure of arrays.
/// Shapes left uncomputed (a frequencies-only solve) are NaN.
#[derive(Debug, Clone, Copy)]
pub(super) struct SoaOutput {
    pub(super) lambda: [Lanes; 6],
    frequencies_hz: [Lanes; 6],
    pub(super) shapes: SymLanes,
    pub(super) order: [Lanes; 6],
    pub(super) sign: [Lanes; 6],
    assembled: [bool; LANES],
    residual_m: Lanes,
    pub(super) converged: [bool; LANES],
}

impl Default for SoaOutput {
    fn default() -> Self {
        Self {
            lambda: [[0.0; LANES]; 6],
            frequencies_hz: [[0.0; LANES]; 6],
            shapes: [[[f64::NAN; LANES]; 6]; 6],
            order: [[0.0; LANES]; 6],
            sign: [[1.0; LANES]; 6],
            assembled: [false; LANES],
            residual_m: [0.0; LANES],
            converged: [false; LANES],
        }
    }
}

impl SoaOutput {
    fn status(&self, l: usize) -> Result<(), SolveFailure> {
        let (min, max) = (self.lambda[0][l], self.lambda[5][l]);
        if !self.assembled[l] {
            Err(SolveFailure::Unassembled {
                residual_m: self.residual_m[l],
            })
        } else if !self.converged[l] {
            Err(SolveFailure::NotConverged)
        } else if !(min > SINGULAR_TOLERANCE * max && max.is_finite()) {
            Err(SolveFailure::Singular { ratio: min / max })
        } else {
            Ok(())
        }
    }

    fn lane(&self, l: usize) -> SampleSolution {
        SampleSolution {
            eigenvalues: std::array::from_fn(|j| self.lambda[j][l]),
            frequencies_hz: std::array::from_fn(|j| self.frequencies_hz[j][l]),
            shapes: unpack_vectors(&self.shapes, &self.order, &self.sign, l),
            status: self.status(l),
        }
    }
}

dispatch!(
    fn solve_dispatch => solve_kernel(
        model: &FastModel,
        x: &SampleLanes,
        shapes: bool,
        out: &mut SoaOutput,
    )
);

dispatch!(
    fn solve_full_dispatch => solve_full_kernel(
        model: &FastModel,
        full: &FullTerms,
        x: &SampleLanes,
        shapes: bool,
        out: &mut SoaOutput,
    )
);

/// The whole model's terms on one batch ([`super::full`]): `K` and `M` at the reference point,
/// `M`'s Cholesky reduction, the batched Jacobi.
#[inline(always)]
fn solve_full_kernel<const FMA: bool>(
    model: &FastModel,
    full: &FullTerms,
    x: &SampleLanes,
    shapes: bool,
    out: &mut SoaOutput,
) {
    let fk = assemble::<FMA>(
        KinematicsInput {
            platform_points: &x.platform,
            base_points: &x.base,
            lengths: &x.lengths,
        },
        &model.assembler.j0_inv,
        model.assembler.assembly_tolerance_m,
    );
    let mut k = elastic_stiffness::<FMA>(full, &fk.legs, x);
    unroll6!(a => {
        unroll6!(b => {
            if b < a {
                k[a][b] = k[b][a];
            }
        });
    });
    let mut assembled = fk.converged;
    let strut = add_scalar_terms(full, x, &fk.legs, &mut k, &mut assembled);
    out.assembled = assembled;
    out.residual_m = fk.residual_m;
    let g = reduction::<FMA>(full, &x.mass, &x.inertia, &x.com, strut.as_ref());
    solve_reduced::<FMA>(&k, &g, shapes, out);
}

/// The whole per-sample model on one batch (see the module doc). Loops around lane loops are
/// unrolled ([`unroll6`]) so that every lane loop vectorises across lanes.
#[inline(always)]
fn solve_kernel<const FMA: bool>(
    model: &FastModel,
    x: &SampleLanes,
    shapes: bool,
    out: &mut SoaOutput,
) {
    let fk = assemble::<FMA>(
        KinematicsInput {
            platform_points: &x.platform,
            base_points: &x.base,
            lengths: &x.lengths,
        },
        &model.assembler.j0_inv,
        model.assembler.assembly_tolerance_m,
    );
    out.assembled = fk.converged;
    out.residual_m = fk.residual_m;

    // K at the centre of mass: Σ k_i J_iᵀ J_i, upper triangle, then mirrored.
    let mut k = [[[0.0; LANES]; 6]; 6];
    unroll6!(i => {
        let leg = &fk.legs[i];
        let p = &x.platform[i];
        let mut j = [[0.0; LANES]; 6];
        for l in 0..LANES {
            let (lx, ly, lz) = (leg[0][l], leg[1][l], leg[2][l]);
            let inv = rsqrt(madd::<FMA>(lx, lx, madd::<FMA>(ly, ly, lz * lz)));
            let (ux, uy, uz) = (lx * inv, ly * inv, lz * inv);
            let rx = p[0][l] - x.com[0][l];
            let ry = p[1][l] - x.com[1][l];
            let rz = p[2][l] - x.com[2][l];
            j[0][l] = ux;
            j[1][l] = uy;
            j[2][l] = uz;
            j[3][l] = madd::<FMA>(ry, uz, -(rz * uy));
            j[4][l] = madd::<FMA>(rz, ux, -(rx * uz));
            j[5][l] = madd::<FMA>(rx, uy, -(ry * ux));
        }
        unroll6!(a => {
            let mut kj = [0.0; LANES];
            for l in 0..LANES {
                kj[l] = x.stiffness[i][l] * j[a][l];
            }
            unroll6!(b => {
                if b >= a {
                    for l in 0..LANES {
                        k[a][b][l] = madd::<FMA>(kj[l], j[b][l], k[a][b][l]);
                    }
                }
            });
        });
    });
    unroll6!(a => {
        unroll6!(b => {
            if b < a {
                k[a][b] = k[b][a];
            }
        });
    });

    // G = Y₀ᵀ D⁻¹, D⁻¹ = diag(m^-1/2 I, L_c⁻¹).
    let y0 = &model.y0;
    let mut g = [[[0.0; LANES]; 6]; 6];
    for l in 0..LANES {
        let [ixx, iyy, izz, ixy, ixz, iyz] = std::array::from_fn(|n| x.inertia[n][l]);
        // L_c = chol(I_c) and its inverse, by reciprocal square roots only.
        let i11 = rsqrt(ixx);
        let l21 = ixy * i11;
        let l31 = ixz * i11;
        let i22 = rsqrt(madd::<FMA>(-l21, l21, iyy));
        let l32 = madd::<FMA>(-l21, l31, iyz) * i22;
        let i33 = rsqrt(madd::<FMA>(-l31, l31, madd::<FMA>(-l32, l32, izz)));
        let i21 = -l21 * i11 * i22;
        let i32 = -l32 * i22 * i33;
        let i31 = -madd::<FMA>(l31, i11, l32 * i21) * i33;
        let sm = rsqrt(x.mass[l]);
        unroll6!(j => {
            g[j][0][l] = y0[0][j] * sm;
            g[j][1][l] = y0[1][j] * sm;
            g[j][2][l] = y0[2][j] * sm;
            // (Y₀ᵀ)_{j,3+b} (L_c⁻¹)_{b,a}, L_c⁻¹ lower triangular.
            let (t0, t1, t2) = (y0[3][j], y0[4][j], y0[5][j]);
            g[j][3][l] = madd::<FMA>(t0, i11, madd::<FMA>(t1, i21, t2 * i31));
            g[j][4][l] = madd::<FMA>(t1, i22, t2 * i32);
            g[j][5][l] = t2 * i33;
        });
    }

    let (amat, v, converged) = reduced_eigen::<FMA>(&g, &k, shapes);
    out.converged = converged;
    eigenvalues_into(&amat, out);
    if !shapes {
        return;
    }

    // Φ_c = Gᵀ V, then Φ_o = T(o - c) Φ_c: translation += θ × (o - c).
    let o = model.reference_m;
    unroll6!(mode => {
        let mut phi = [[0.0; LANES]; 6];
        unroll6!(a => {
            unroll6!(j => {
                for l in 0..LANES {
                    phi[a][l] = madd::<FMA>(g[j][a][l], v[j][mode][l], phi[a][l]);
                }
            });
        });
        for l in 0..LANES {
            let rx = o[0] - x.com[0][l];
            let ry = o[1] - x.com[1][l];
            let rz = o[2] - x.com[2][l];
            let (tx, ty, tz) = (phi[3][l], phi[4][l], phi[5][l]);
            phi[0][l] += madd::<FMA>(ty, rz, -(tz * ry));
            phi[1][l] += madd::<FMA>(tz, rx, -(tx * rz));
            phi[2][l] += madd::<FMA>(tx, ry, -(ty * rx));
        }
        unroll6!(dof => {
            out.shapes[dof][mode] = phi[dof];
        });
    });
    out.sign = signs(&out.shapes);
}

/// Each lane's eigenvalues from the diagonal of the diagonalised `A`, sorted ascending (their
/// order kept), and the frequencies `√max(λ, 0) / 2π` (Hz).
#[inline(always)]
pub(super) fn eigenvalues_into(amat: &SymLanes, out: &mut SoaOutput) {
    unroll6!(j => {
        out.lambda[j] = amat[j][j];
    });
    out.order = ascending(&mut out.lambda);
    unroll6!(j => {
        for l in 0..LANES {
            let lambda = out.lambda[j][l];
            let clamped = if lambda > 0.0 { lambda } else { 0.0 };
            out.frequencies_hz[j][l] = clamped.sqrt() * (1.0 / std::f64::consts::TAU);
        }
    });
}

/// The eigen-decomposition of the reduced stiffness `A = G K Gᵀ` (`K` symmetric): `H = G K`,
/// then the upper triangle of `H Gᵀ`, mirrored (Jacobi reads and writes both triangles),
/// diagonalised by [`jacobi`] from `V = I`. Returns the rotated `A` (its diagonal the
/// eigenvalues, unsorted), `V` (its columns the eigenvectors of `A`; the identity unless
/// `vectors`) and, per lane, whether Jacobi converged.
#[inline(always)]
pub(super) fn reduced_eigen<const FMA: bool>(
    g: &SymLanes,
    k: &SymLanes,
    vectors: bool,
) -> (SymLanes, SymLanes, [bool; LANES]) {
    let mut amat = [[[0.0; LANES]; 6]; 6];
    unroll6!(j => {
        let mut h = [[0.0; LANES]; 6];
        unroll6!(b => {
            unroll6!(a => {
                for l in 0..LANES {
                    h[b][l] = madd::<FMA>(g[j][a][l], k[a][b][l], h[b][l]);
                }
            });
        });
        unroll6!(m => {
            if m >= j {
                let mut s = [0.0; LANES];
                unroll6!(b => {
                    for l in 0..LANES {
                        s[l] = madd::<FMA>(h[b][l], g[m][b][l], s[l]);
                    }
                });
                amat[j][m] = s;
                amat[m][j] = s;
            }
        });
    });
    let mut v = [[[0.0; LANES]; 6]; 6];
    unroll6!(i => {
        v[i][i] = [1.0; LANES];
    });
    let (converged, _) = jacobi::<FMA>(&mut amat, &mut v, vectors);
    (amat, v, converged)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Parameters whose every number is distinct (`seed` and its position).
    fn distinct(seed: f64) -> SampleParameters {
        let mut next = 0.0;
        let mut v = || {
            next += 1.0;
            seed + next
        };
        SampleParameters {
            base_points_m: std::array::from_fn(|_| std::array::from_fn(|_| v())),
            platform_points_m: std::array::from_fn(|_| std::array::from_fn(|_| v())),
            leg_lengths_m: std::array::from_fn(|_| v()),
            leg_stiffness_n_per_m: std::array::from_fn(|_| v()),
            mass_kg: v(),
            inertia_kg_m2: std::array::from_fn(|_| v()),
            center_of_mass_m: std::array::from_fn(|_| v()),
            bending_scale: std::array::from_fn(|_| v()),
            joint_scale: std::array::from_fn(|_| v()),
            strut_mass_scale: std::array::from_fn(|_| v()),
            preload_n: std::array::from_fn(|_| v()),
        }
    }

    #[test]
    fn each_lane_holds_its_own_sample_field_by_field() {
        let idle = distinct(1000.0);
        let samples: Vec<_> = (0..LANES).map(|l| distinct(100.0 * l as f64)).collect();
        let x = SampleLanes::from_lanes(
            std::array::from_fn(|l| (l % 3 != 1).then_some(&samples[l])),
            &idle,
        );
        for (l, s) in samples.iter().enumerate() {
            let want = if l % 3 != 1 { s } else { &idle };
            assert_eq!(x.lane(l), *want, "lane {l}");
        }
        // The kernels' fields are the samples' fields.
        assert_eq!(x.mass[2], samples[2].mass_kg);
        assert_eq!(x.platform[4][1][0], samples[0].platform_points_m[4][1]);
        assert_eq!(x.joints[5][3], samples[3].joint_scale[5]);
    }
}
