//! The general path of a Monte Carlo sample: the whole as-built model, assembled like the
//! nominal one ([`crate::assembled`], [`crate::system::LinearSystem`]) and solved by
//! [`crate::modes::Modes`]. On a fixed base it is the reference the fast path
//! ([`crate::fast`]) is tested against, and it solves the samples the fast path cannot carry;
//! on a free base it solves every sample.
//!
//! 1. the parts are assembled by the fast path's kinematics ([`Assembler::assemble_lanes`]):
//!    the platform stays in `{P}`, the base body settles at `b_i(x) = R b_i + s` so that
//!    every as-built leg spans its as-built points, with the leg vectors `Lᵢ = pᵢ - b_i(x)`;
//! 2. each leg keeps its model with the sample's axial stiffness `kᵢ` (given directly for an
//!    axial leg, as a factor on the axial term of a chain or a leg matrix), its bending and
//!    joint terms scaled by the sample's factors, its preload and its strut mass scaled
//!    ([`crate::fast::full::sample_legs`], shared with the fast path); the platform gets the
//!    sample's mass, inertia and centre of mass;
//! 3. `K` (every term, at the as-built geometry) is assembled ([`crate::assembled::assemble`]).
//!
//! Then, on a **fixed base**, the as-built geometry is `bᵢ' = pᵢ - Lᵢ`, `pᵢ` in `{P}`; gravity
//! keeps its platform-frame value; `K` and `M` (platform and struts) are the 6x6 of the
//! platform on its legs and [`Modes`] gives the six frequencies and shapes at the reference
//! point.
//!
//! On a **free base** nothing is held, and the as-built model is written in the base body's
//! frame (`{P}` at the nominal assembly), where the base body, its appendages and the reference
//! point `o` keep their nominal places: the base points are the sampled `bᵢ`, the platform
//! points `bᵢ + Rᵀ Lᵢ`, the platform's centre of mass `Rᵀ (c - s)` and inertia `Rᵀ I_c R`
//! (the platform moved by the inverse of the base's settling, which leaves every relative
//! position as assembled). This as-built model (geometry, legs, platform replaced in a copy of
//! the nominal [`Model`]; the base and appendages nominal, the file has no tolerance for them)
//! with its `K` goes through the same whole-model assembly as every other command
//! ([`LinearSystem::of_model_with`]: platform, base and appendage DOFs) and [`Modes`]; the six
//! rigid-body modes are removed by [`Modes::flexible`]. A sample is valid when it has as many
//! flexible modes as the nominal model; its shapes are over the whole model's DOFs
//! ([`LinearSystem::dofs`]), in the base frame's axes. (Gravity is refused on a free base by
//! the model's validation, so none enters.)
//!
//! For the nominal parts this is the nominal model, to round-off.

use crate::assembled::{AssemblyInput, LegScales, assemble};
use crate::fast::full::{sample_legs, sample_platform};
use crate::fast::{Assembled, Assembler, LANES, SampleParameters, SampleSolution, SolveFailure};
use crate::geometry::{Geometry, LEG_COUNT};
use crate::inertia::RigidBody;
use crate::leg::LegProperties;
use crate::math::{Mat3, Mat6, Vec3, to_dynamic};
use crate::model::Model;
use crate::modes::Modes;
use crate::stiffness::SINGULAR_TOLERANCE;
use crate::system::LinearSystem;

/// One sample's modes as a run reports them (its worst sample, [`super::MonteCarlo::sample`]):
/// the six of a fixed base, or the whole model's flexible modes on a free base.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleModes {
    /// Eigenvalues `λ_j = ω_j²` ((rad/s)²), ascending.
    pub eigenvalues: Vec<f64>,
    /// Natural frequencies (Hz), ascending.
    pub frequencies_hz: Vec<f64>,
    /// Mass-normalised mode shapes: `shapes[j]` is mode `j` over the model's DOFs (the
    /// platform's twist `[x, y, z, rx, ry, rz]` at the reference point on a fixed base; the
    /// whole model's [`LinearSystem::dofs`] on a free one).
    pub shapes: Vec<Vec<f64>>,
}

impl From<&SampleSolution> for SampleModes {
    fn from(s: &SampleSolution) -> Self {
        Self {
            eigenvalues: s.eigenvalues.to_vec(),
            frequencies_hz: s.frequencies_hz.to_vec(),
            shapes: s.shapes.iter().map(|v| v.to_vec()).collect(),
        }
    }
}

/// A model prepared for the general path.
#[derive(Debug, Clone)]
pub struct GeneralPath {
    model: Model,
}

/// A sample's as-built parts in the frame of its model: geometry, legs, platform, leg factors.
struct AsBuilt {
    geometry: Geometry,
    legs: [LegProperties; LEG_COUNT],
    platform: RigidBody,
    scales: LegScales,
}

impl GeneralPath {
    /// The general path of `model`.
    pub fn new(model: &Model) -> Self {
        Self {
            model: model.clone(),
        }
    }

    /// Solves up to [`LANES`] samples of a fixed base (`None`: an idle lane, left unsolved).
    pub fn solve_lanes(
        &self,
        assembler: &Assembler,
        samples: [Option<&SampleParameters>; LANES],
    ) -> [SampleSolution; LANES] {
        let assembled = assembler.assemble_lanes(samples);
        std::array::from_fn(|l| match (samples[l], assembled[l]) {
            (Some(s), Ok(a)) => self.solve(s, &a.legs),
            (_, Err(e)) => failed(e),
            (None, Ok(_)) => failed(SolveFailure::NotConverged),
        })
    }

    /// One sample of a fixed base, given its assembled leg vectors `pᵢ - bᵢ'` (module doc).
    pub fn solve(&self, s: &SampleParameters, legs: &[[f64; 3]; LEG_COUNT]) -> SampleSolution {
        let platform_points = s.platform_points_m.map(Vec3::from);
        let base = std::array::from_fn(|i| platform_points[i] - Vec3::from(legs[i]));
        let Some(parts) = self.as_built(s, base, platform_points, sample_platform(s)) else {
            return failed(SolveFailure::Unassembled { residual_m: 0.0 });
        };
        let a = self.assemble(&parts);
        let Ok(modes) = Modes::try_new(&to_dynamic(&a.stiffness), &to_dynamic(&a.mass)) else {
            return failed(SolveFailure::Singular { ratio: 0.0 });
        };
        let lambda = modes.eigenvalues();
        let (min, max) = (lambda[0], lambda[5]);
        let status = if min > SINGULAR_TOLERANCE * max && max.is_finite() {
            Ok(())
        } else {
            Err(SolveFailure::Singular { ratio: min / max })
        };
        let f = modes.frequencies_hz();
        SampleSolution {
            eigenvalues: std::array::from_fn(|j| lambda[j]),
            frequencies_hz: std::array::from_fn(|j| f[j]),
            shapes: std::array::from_fn(|j| std::array::from_fn(|d| modes.shapes()[(d, j)])),
            status,
        }
    }

    /// Solves up to [`LANES`] samples of a free base, each with `flexible` flexible modes to be
    /// valid (`None`: an idle lane, left unsolved).
    pub fn solve_whole_lanes(
        &self,
        assembler: &Assembler,
        samples: [Option<&SampleParameters>; LANES],
        flexible: usize,
    ) -> [Result<SampleModes, SolveFailure>; LANES] {
        let assembled = assembler.assemble_lanes(samples);
        std::array::from_fn(|l| match (samples[l], assembled[l]) {
            (Some(s), Ok(a)) => self.solve_whole(s, &a, flexible),
            (_, Err(e)) => Err(e),
            (None, Ok(_)) => Err(SolveFailure::NotConverged),
        })
    }

    /// The whole model of a free base (the model's DOFs) with the as-built hexapod of one
    /// assembled sample (module doc).
    pub fn as_built_system(&self, s: &SampleParameters, a: &Assembled) -> Option<LinearSystem> {
        let rotation = Mat3::from_fn(|r, c| a.base_rotation[r][c]);
        let back = |v: Vec3| rotation.transpose() * v;
        let base = s.base_points_m.map(Vec3::from);
        let platform_points = std::array::from_fn(|i| base[i] + back(Vec3::from(a.legs[i])));
        let sampled = sample_platform(s);
        let platform = RigidBody {
            mass_kg: sampled.mass_kg,
            inertia_kg_m2: rotation.transpose() * sampled.inertia_kg_m2 * rotation,
            center_of_mass_m: back(sampled.center_of_mass_m - Vec3::from(a.base_translation_m)),
        };
        let parts = self.as_built(s, base, platform_points, platform)?;
        let k = self.assemble(&parts).stiffness;
        let model = Model {
            geometry: parts.geometry,
            legs: parts.legs,
            platform: parts.platform,
            ..self.model.clone()
        };
        // C does not enter the undamped modes.
        Some(LinearSystem::of_model_with(&model, &k, &Mat6::zeros()))
    }

    /// One sample of a free base: the whole model's flexible modes (module doc), valid when
    /// there are `flexible` of them.
    pub fn solve_whole(
        &self,
        s: &SampleParameters,
        a: &Assembled,
        flexible: usize,
    ) -> Result<SampleModes, SolveFailure> {
        let system = self
            .as_built_system(s, a)
            .ok_or(SolveFailure::Unassembled { residual_m: 0.0 })?;
        let modes = system
            .modes()
            .map_err(|_| SolveFailure::Singular { ratio: 0.0 })?;
        let keep = modes.flexible();
        let lambda = modes.eigenvalues();
        if keep.len() != flexible {
            // As many rigid-body modes as the nominal model, else a motion the hexapod no
            // longer restrains (or one it restrains that it should not).
            let first = modes.len().saturating_sub(flexible).min(modes.len() - 1);
            return Err(SolveFailure::Singular {
                ratio: lambda[first] / lambda[modes.len() - 1],
            });
        }
        Ok(SampleModes {
            eigenvalues: keep.eigenvalues().iter().copied().collect(),
            frequencies_hz: keep.frequencies_hz().iter().copied().collect(),
            shapes: keep.shape_vectors(),
        })
    }

    /// The sample's parts at the given attachment points (`None`: the points make no
    /// geometry).
    fn as_built(
        &self,
        s: &SampleParameters,
        base: [Vec3; LEG_COUNT],
        platform_points: [Vec3; LEG_COUNT],
        platform: RigidBody,
    ) -> Option<AsBuilt> {
        let geometry = Geometry::try_from_points(base, platform_points).ok()?;
        let lengths = geometry.legs().map(|l| l.length_m);
        let (legs, scales) = sample_legs(&self.model.legs, s, &lengths);
        Some(AsBuilt {
            geometry,
            legs,
            platform,
            scales,
        })
    }

    /// `K` and `M` of the platform on its as-built legs at the reference point.
    fn assemble(&self, parts: &AsBuilt) -> crate::assembled::AssembledModel {
        assemble(&AssemblyInput {
            geometry: &parts.geometry,
            legs: &parts.legs,
            platform: &parts.platform,
            reference_m: self.model.reference_m,
            gravity_m_per_s2: self.model.gravity_m_per_s2,
            scales: parts.scales,
        })
    }
}

/// A failed sample's solution.
fn failed(e: SolveFailure) -> SampleSolution {
    SampleSolution {
        status: Err(e),
        ..crate::fast::batch_model::EMPTY_SOLUTION
    }
}
