//! The general path of a Monte Carlo sample: the whole as-built model, assembled like the
//! nominal one ([`crate::assembled`]) and solved by [`crate::modes::Modes`]. It is the
//! reference the fast path ([`crate::fast`]) is tested against, and it solves the samples the
//! fast path cannot carry:
//!
//! 1. the parts are assembled by the fast path's kinematics ([`FastModel::assemble_lanes`]):
//!    the platform stays in `{P}`, the base settles so that every as-built leg spans its
//!    as-built points; the as-built geometry is `bᵢ' = pᵢ - Lᵢ`, `pᵢ`;
//! 2. each leg keeps its model with the sample's axial stiffness `kᵢ` (given directly for an
//!    axial leg, as a factor on the axial term of a chain or a leg matrix), its bending and
//!    joint terms scaled by the sample's factors, its preload and its strut mass scaled
//!    ([`crate::fast::full::sample_legs`], shared with the fast path); the platform gets the
//!    sample's mass, inertia and centre of mass; gravity keeps its platform-frame value;
//! 3. `K` (every term, at the as-built geometry) and `M` (platform and struts) are assembled
//!    ([`crate::assembled::assemble`]) and solved ([`crate::modes::Modes`]).
//!
//! For the nominal parts this is the nominal model, to round-off.

use crate::assembled::{AssemblyInput, assemble};
use crate::fast::full::{sample_legs, sample_platform};
use crate::fast::{FastModel, LANES, SampleParameters, SampleSolution, SolveFailure};
use crate::geometry::{Geometry, LEG_COUNT};
use crate::leg::LegProperties;
use crate::math::{Vec3, to_dynamic};
use crate::model::Model;
use crate::modes::Modes;
use crate::stiffness::SINGULAR_TOLERANCE;

/// A model prepared for the general path.
#[derive(Debug, Clone)]
pub struct GeneralPath {
    legs: [LegProperties; LEG_COUNT],
    reference_m: Vec3,
    gravity_m_per_s2: Vec3,
}

impl GeneralPath {
    /// The general path of `model`.
    pub fn new(model: &Model) -> Self {
        Self {
            legs: model.legs,
            reference_m: model.reference_m,
            gravity_m_per_s2: model.gravity_m_per_s2,
        }
    }

    /// Solves up to [`LANES`] samples (`None`: an idle lane, left unsolved).
    pub fn solve_lanes(
        &self,
        fast: &FastModel,
        samples: [Option<&SampleParameters>; LANES],
    ) -> [SampleSolution; LANES] {
        let legs = fast.assemble_lanes(samples);
        std::array::from_fn(|l| match (samples[l], legs[l]) {
            (Some(s), Ok(legs)) => self.solve(s, &legs),
            (_, Err(e)) => failed(e),
            (None, Ok(_)) => failed(SolveFailure::NotConverged),
        })
    }

    /// One sample, given its assembled leg vectors `pᵢ - bᵢ'` (module doc).
    pub fn solve(&self, s: &SampleParameters, legs: &[[f64; 3]; LEG_COUNT]) -> SampleSolution {
        let platform_points = s.platform_points_m.map(Vec3::from);
        let base = std::array::from_fn(|i| platform_points[i] - Vec3::from(legs[i]));
        let Ok(geometry) = Geometry::try_from_points(base, platform_points) else {
            return failed(SolveFailure::Unassembled { residual_m: 0.0 });
        };
        let lengths = geometry.legs().map(|l| l.length_m);
        let (props, scales) = sample_legs(&self.legs, s, &lengths);
        let platform = sample_platform(s);
        let a = assemble(&AssemblyInput {
            geometry: &geometry,
            legs: &props,
            platform: &platform,
            reference_m: self.reference_m,
            gravity_m_per_s2: self.gravity_m_per_s2,
            scales,
        });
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
}

/// A failed sample's solution.
fn failed(e: SolveFailure) -> SampleSolution {
    SampleSolution {
        status: Err(e),
        ..crate::fast::batch_model::EMPTY_SOLUTION
    }
}
