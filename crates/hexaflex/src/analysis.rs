//! The core pipeline on a validated model: leg stiffnesses, `K`, `M`, modes and the Table A2
//! impulse responses, all at the model's reference point in the platform frame.

use nalgebra::DMatrix;

use crate::geometry::LEG_COUNT;
use crate::math::Mat6;
use crate::model::Model;
use crate::modes::{Modes, ModesError};
use crate::response::{ImpulseResponse, table_a2};
use crate::stiffness::{Stiffness, hexapod_stiffness};

impl Model {
    /// Each leg's axial stiffness (N/m) at its equilibrium length.
    pub fn axial_stiffnesses_n_per_m(&self) -> [f64; LEG_COUNT] {
        std::array::from_fn(|i| {
            self.legs[i]
                .axial
                .stiffness_n_per_m(self.geometry.legs()[i].length_m)
        })
    }

    /// The hexapod stiffness `K` at the reference point (Eqs. 25-27, corrected).
    pub fn stiffness(&self) -> Stiffness {
        hexapod_stiffness(
            &self.geometry,
            &self.axial_stiffnesses_n_per_m(),
            &self.reference_m,
        )
    }

    /// The legs' axial dampers aggregated like the stiffness: `C = Σ cᵢ Jᵢᵀ Jᵢ` at the
    /// reference point (N s/m, ...). Zero when no leg has a damper.
    pub fn damping_matrix(&self) -> Mat6 {
        let c = std::array::from_fn(|i| self.legs[i].damping_n_s_per_m);
        hexapod_stiffness(&self.geometry, &c, &self.reference_m).matrix
    }

    /// The platform's mass matrix `M` at the reference point.
    pub fn mass_matrix(&self) -> Mat6 {
        self.platform.mass_matrix_at(&self.reference_m)
    }
}

/// Everything the core model derives from a [`Model`].
#[derive(Debug, Clone)]
pub struct Analysis {
    /// `K` at the reference point.
    pub stiffness: Stiffness,
    /// `M` at the reference point.
    pub mass_matrix: Mat6,
    /// The natural modes of `(K, M)`.
    pub modes: Modes,
    /// The six Table A2 responses, in input order `fx, fy, fz, tx, ty, tz`.
    pub table_a2: Vec<ImpulseResponse>,
}

impl Analysis {
    /// Runs the core pipeline with the given Table A2 impulse (N s, N m s).
    pub fn try_new(model: &Model, impulse: f64) -> Result<Self, ModesError> {
        let stiffness = model.stiffness();
        let mass_matrix = model.mass_matrix();
        let modes = Modes::try_new(&to_dynamic(&stiffness.matrix), &to_dynamic(&mass_matrix))?;
        let table_a2 = table_a2(&modes, impulse);
        Ok(Self {
            stiffness,
            mass_matrix,
            modes,
            table_a2,
        })
    }
}

/// A 6x6 matrix as a dynamically sized one.
pub fn to_dynamic(m: &Mat6) -> DMatrix<f64> {
    DMatrix::from_fn(6, 6, |i, j| m[(i, j)])
}
