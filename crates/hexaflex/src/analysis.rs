//! The pipeline on a validated model: leg stiffnesses, `K` (every term: axial, bending,
//! joints, geometric), `C`, `M`, the undamped and damped modes and the Table A2 impulse
//! responses, all at the model's reference point in the platform frame.

use crate::damping::{DampedMode, DampedSystem, DampingError};
use crate::geometry::LEG_COUNT;
use crate::math::{Mat6, to_dynamic};
use crate::model::Model;
use crate::modes::{Modes, ModesError};
use crate::response::{ImpulseResponse, table_a2, table_a2_damped};
use crate::stiffness::Stiffness;

impl Model {
    /// Each leg's axial stiffness (N/m) at its equilibrium length.
    pub fn axial_stiffnesses_n_per_m(&self) -> [f64; LEG_COUNT] {
        std::array::from_fn(|i| {
            self.legs[i]
                .axial
                .stiffness_n_per_m(self.geometry.legs()[i].length_m)
        })
    }

    /// The legs' elastic stiffness at the reference point: `Σ K_i` (Eqs. 19-27, corrected),
    /// without the geometric stiffness. For axial-only legs this is the core model's
    /// [`crate::stiffness::hexapod_stiffness`], bit for bit.
    pub fn elastic_stiffness(&self) -> Mat6 {
        self.assembled().elastic
    }

    /// The hexapod stiffness `K` at the reference point: the legs' elastic stiffness plus the
    /// geometric stiffness of their preloads and the platform's weight ([`crate::assembled`]).
    pub fn stiffness(&self) -> Stiffness {
        Stiffness {
            matrix: self.assembled().stiffness,
            reference_m: self.reference_m,
        }
    }

    /// The mass matrix `M` at the reference point: the platform's plus the struts'
    /// small-motion mass matrices ([`crate::assembled`]; the platform's alone for massless
    /// struts).
    pub fn mass_matrix(&self) -> Mat6 {
        self.assembled().mass
    }

    /// The platform's own mass matrix at the reference point (no strut mass).
    pub fn platform_mass_matrix(&self) -> Mat6 {
        self.platform.mass_matrix_at(&self.reference_m)
    }
}

/// Everything the model derives from a [`Model`].
#[derive(Debug, Clone)]
pub struct Analysis {
    /// `K` at the reference point.
    pub stiffness: Stiffness,
    /// `M` at the reference point.
    pub mass_matrix: Mat6,
    /// The natural modes of `(K, M)`.
    pub modes: Modes,
    /// `C` at the reference point (zero for an undamped model).
    pub damping_matrix: Mat6,
    /// The damped modes, in the order of the natural modes; `None` for an undamped model.
    pub damped_modes: Option<Vec<DampedMode>>,
    /// The six Table A2 responses, in input order `fx, fy, fz, tx, ty, tz` (decaying sines for
    /// a damped model).
    pub table_a2: Vec<ImpulseResponse>,
}

/// Why the pipeline cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// The undamped modes cannot be computed.
    #[error(transparent)]
    Modes(#[from] ModesError),
    /// The damped modes or the damped responses cannot be computed.
    #[error(transparent)]
    Damping(#[from] DampingError),
}

impl Analysis {
    /// Runs the pipeline with the given Table A2 impulse (N s, N m s).
    pub fn try_new(model: &Model, impulse: f64) -> Result<Self, AnalysisError> {
        let assembled = model.assembled();
        let stiffness = Stiffness {
            matrix: assembled.stiffness,
            reference_m: model.reference_m,
        };
        let mass_matrix = assembled.mass;
        let modes = Modes::try_new(&to_dynamic(&stiffness.matrix), &to_dynamic(&mass_matrix))?;
        let damping_matrix = model.damping_matrix();
        let (damped_modes, table_a2) = if damping_matrix == Mat6::zeros() {
            (None, table_a2(&modes, impulse))
        } else {
            let system = DampedSystem::try_new(&modes, &to_dynamic(&damping_matrix))?;
            (
                Some(system.modes().to_vec()),
                table_a2_damped(&system, impulse)?,
            )
        };
        Ok(Self {
            stiffness,
            mass_matrix,
            modes,
            damping_matrix,
            damped_modes,
            table_a2,
        })
    }
}
