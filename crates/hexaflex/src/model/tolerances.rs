//! Manufacturing tolerances (the model file's `[tolerances]`, validated): what each one
//! perturbs, and how. The Monte Carlo ([`crate::uncertainty`]) draws them.
//!
//! Every tolerance is one standard deviation `σ` of an independent error, drawn per sample
//! from the chosen [`Distribution`] (normal, or uniform on `±√3 σ`):
//!
//! | key | error | applied as |
//! | --- | --- | --- |
//! | `leg_stiffness_rel` | relative, per leg | `k_i = k_i(l_i) (1 + σ z)`; a beam leg's `k_i(l_i) = E A / l_i` uses its as-built length |
//! | `attachment_point_m` | m, per coordinate of each attachment point | `p_i += σ z`, `b_i += σ z`; legs that share a point in the nominal model (the 6-3 platform points) share its error |
//! | `leg_length_m` | m, per leg | `l_i += σ z`: the leg is made that long |
//! | `mass_rel` | relative | `m (1 + σ z)` |
//! | `inertia_rel` | relative, per entry of the inertia tensor | `I_jk (1 + σ z_jk)`, six independent entries (`xx, yy, zz, xy, xz, yz`), kept symmetric; zero products of inertia stay zero |
//! | `center_of_mass_m` | m, per coordinate | `c += σ z` |
//! | `bending_stiffness_rel` | relative, per leg | the leg's bending term (beam bending, shear and torsion, the non-axial part of a leg matrix) `× (1 + σ z)` |
//! | `joint_stiffness_rel` | relative, per leg | the leg's flexure-joint term `× (1 + σ z)` |
//! | `strut_mass_rel` | relative, per leg | the strut's mass and inertia `× (1 + σ z)` |
//! | `preload_n` | N, per leg | `T_i += σ z` |
//!
//! The last four apply to the whole model's terms ([`crate::assembled`]); a model that has any
//! of those terms (or gravity, or a preload) runs on the fast path's full kernel
//! ([`crate::fast::full`]), which evaluates them per sample. The axial stiffness of a chain leg
//! (a beam, or a rigid strut between joints) is the sampled `k_i`, like an axial leg's.
//!
//! The hexapod is then assembled from its as-built parts: the platform settles where every
//! as-built leg spans its as-built points (see [`crate::fast::kinematics`]), so point and
//! length errors move the platform and change the legs' directions. A sample whose parts are
//! physically impossible (a leg of non-positive length, a stiffness or mass not positive, an
//! inertia tensor that is not positive definite or breaks the triangle inequality by more than
//! [`crate::inertia::TRIANGLE_TOLERANCE`], legs that cannot reach their points, a singular
//! stiffness) is counted as failed, never dropped.
//!
//! Every key is the hexapod's (its legs, attachment points and platform). On a free base the
//! base body and the appendages keep their nominal values: the table has no key for them
//! ([`crate::uncertainty::general`]).

use serde::{Deserialize, Serialize};

/// How a toleranced quantity is distributed about its nominal value.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Distribution {
    /// Gaussian with the given standard deviation.
    #[default]
    Normal,
    /// Uniform on `±√3 σ`, which has the standard deviation `σ`.
    Uniform,
}

/// One standard deviation of each manufacturing error (see the module doc). All zero means the
/// nominal model.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct Tolerances {
    /// Relative error of each leg's axial stiffness.
    pub leg_stiffness_rel: f64,
    /// Error of each coordinate of each attachment point (m).
    pub attachment_point_m: f64,
    /// Error of each leg's length (m).
    pub leg_length_m: f64,
    /// Relative error of the platform mass.
    pub mass_rel: f64,
    /// Relative error of each entry of the inertia tensor.
    pub inertia_rel: f64,
    /// Error of each coordinate of the centre of mass (m).
    pub center_of_mass_m: f64,
    /// Relative error of each leg's bending term.
    pub bending_stiffness_rel: f64,
    /// Relative error of each leg's flexure-joint term.
    pub joint_stiffness_rel: f64,
    /// Relative error of each strut's mass and inertia.
    pub strut_mass_rel: f64,
    /// Error of each leg's preload (N).
    pub preload_n: f64,
    /// How the errors are distributed.
    pub distribution: Distribution,
}

/// The tolerance keys of the whole model's terms, in the order of
/// [`Tolerances::leg_term_values`].
pub const LEG_TERM_TOLERANCE_KEYS: [&str; 4] = [
    "bending_stiffness_rel",
    "joint_stiffness_rel",
    "strut_mass_rel",
    "preload_n",
];

/// The tolerance keys, in the order of [`Tolerances::values`].
pub const TOLERANCE_KEYS: [&str; 6] = [
    "leg_stiffness_rel",
    "attachment_point_m",
    "leg_length_m",
    "mass_rel",
    "inertia_rel",
    "center_of_mass_m",
];

impl Tolerances {
    /// The same tolerances with the leg-term ones set, in the order of
    /// [`LEG_TERM_TOLERANCE_KEYS`].
    pub fn with_leg_terms(mut self, v: [f64; 4]) -> Self {
        self.bending_stiffness_rel = v[0];
        self.joint_stiffness_rel = v[1];
        self.strut_mass_rel = v[2];
        self.preload_n = v[3];
        self
    }

    /// The leg-term tolerances in the order of [`LEG_TERM_TOLERANCE_KEYS`].
    pub fn leg_term_values(&self) -> [f64; 4] {
        [
            self.bending_stiffness_rel,
            self.joint_stiffness_rel,
            self.strut_mass_rel,
            self.preload_n,
        ]
    }

    /// Tolerances from their values in the order of [`TOLERANCE_KEYS`].
    pub fn from_values(v: [f64; 6], distribution: Distribution) -> Self {
        Self {
            leg_stiffness_rel: v[0],
            attachment_point_m: v[1],
            leg_length_m: v[2],
            mass_rel: v[3],
            inertia_rel: v[4],
            center_of_mass_m: v[5],
            distribution,
            ..Default::default()
        }
    }

    /// The values in the order of [`TOLERANCE_KEYS`].
    pub fn values(&self) -> [f64; 6] {
        [
            self.leg_stiffness_rel,
            self.attachment_point_m,
            self.leg_length_m,
            self.mass_rel,
            self.inertia_rel,
            self.center_of_mass_m,
        ]
    }

    /// Whether every tolerance is zero (every sample is then the nominal model).
    pub fn is_zero(&self) -> bool {
        self.values()
            .iter()
            .chain(&self.leg_term_values())
            .all(|&v| v == 0.0)
    }
}
