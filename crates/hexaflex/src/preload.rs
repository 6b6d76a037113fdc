//! Preload and geometric stiffness: the stiffness that the legs' axial forces at equilibrium
//! add, the leg tensions that carry the platform's weight in a 1 g ground test, and the Euler
//! buckling check of compressed beam legs.
//!
//! # Total potential
//!
//! With the platform's twist `x = [δ; θ]` at the reference point `o` (finite motion: rotation
//! `exp([θ]×)` about `o`, then translation `δ`), leg `i` has length `L_i(x) = |o + δ +
//! R(θ) r_i - b_i|`, `r_i = p_i - o`. A leg in tension `T_i` at equilibrium stores
//! `V_i = T_i (L_i - l_i) + ½ k_i (L_i - l_i)² + ...`, and the platform's weight `W = m g`
//! acts at its centre of mass `c`, `r_c = c - o`. The Hessian of the total potential
//! `Π = Σ V_i - W · c(x)` at `x = 0` is `K = K_elastic + K_G`, with
//!
//! ```text
//! K_G = Σᵢ (Tᵢ / lᵢ) T(rᵢ)ᵀ diag(I - uᵢuᵢᵀ, 0) T(rᵢ)                    string term
//!     + Σᵢ Tᵢ diag(0, sym(uᵢ rᵢᵀ) - (uᵢ · rᵢ) I)                         rotation of rᵢ
//!     + diag(0, (W · r_c) I - sym(W r_cᵀ))                               the weight's
//! ```
//!
//! (`sym(A) = (A + Aᵀ)/2`). Derivation: `a = δ + θ × r + ½ θ × (θ × r) + O(|x|³)` is the motion
//! of the platform point, and `L = |l u + a| = l + u · a + (|a|² - (u · a)²) / (2 l) + O(|a|³)`.
//! The quadratic part of `u · a` is `½ ((u · θ)(θ · r) - (u · r)|θ|²)`, whose Hessian is the
//! second line; the second-order part of the norm, with `a ≈ δ - [r]× θ = [I, -[r]×] x` (the top
//! rows of the transport `T(r)`), is the first: the classical `(T / L)(I - u uᵀ)` transported
//! like the rest. The weight `-W · (½ θ × (θ × r_c))` gives the third. The tests check `K_G`
//! against central finite differences of `Π` (`tests/integration/leg_physics.rs`).
//!
//! At equilibrium (`Σ Tᵢ Jᵢᵀ = [W; r_c × W]`) the antisymmetric parts cancel and `K` is the
//! same whatever the reference point; the frequencies do not depend on it. A hexapod is
//! statically determinate, so preloads that are not carried by the weight need an external
//! wrench to hold them; hexaflex takes it as a load whose potential is linear in the twist at
//! the reference point (no load stiffness of its own) and warns.
//!
//! # Weight in a 1 g test
//!
//! Under `[environment] gravity = g` (m/s², platform frame), the tensions that carry the weight
//! solve the axial statics `Σ Tᵢ Jᵢᵀ = [m g; r_c × m g]` (legs pull the platform towards the
//! base; a leg supporting it is in compression, `T < 0`). For legs with bending stiffness this
//! assigns the whole weight to the axial forces, neglecting the small share carried in bending
//! (the relative size of the legs' transverse to axial stiffness). In orbit (0 g) only the
//! preloads remain; [`crate::ground_test`] compares the two.
//!
//! # Beam legs: the beam-column terms
//!
//! The string term `(T / l)(I - u uᵀ)` is the geometric stiffness of a leg that stays straight
//! (a rigid strut between joints). A beam strut bends, and its axial force does work on the
//! bending too: the leg's own term is then the consistent geometric stiffness of the beam in its
//! chain ([`crate::leg::LegChain::geometric_stiffness_at_platform_point`]: `6T/5l` laterally,
//! `-T/10` coupling and `2Tl/15` in rotation for a clamped-clamped beam instead of `T/l`), which
//! replaces the string term in the first line above; the other two lines are unchanged. It is
//! the exact first-order term in `T` of the Euler-Bernoulli beam-column. A given leg matrix or
//! modal summary keeps the string term (its internal shape is not known). Near buckling the
//! first-order term is not enough, so a beam leg's compression must stay below its Euler load
//! `π² E I_min / (K l)²` ([`crate::leg::beam`]; a flexure end counts as pinned, which is
//! conservative).
//!
//! # External preload wrenches
//!
//! A hexapod is statically determinate, so any non-zero preload `Tᵢ,pre` needs an external
//! wrench `Σ Tᵢ,pre Jᵢᵀ` at the reference point to hold the platform. hexaflex's convention: that
//! wrench is a dead load at the reference point, its potential linear in the platform's twist
//! there (no stiffness of its own), and the model warns. Its moment then turns with the platform
//! about the reference point, so with preloads the frequencies depend on where the reference
//! point is (the weight, applied at the centre of mass, does not make them depend on it).

use nalgebra::Matrix6;

use crate::geometry::{Geometry, LEG_COUNT};
use crate::leg::beam::ColumnEnds;
use crate::leg::joint::Rotational;
use crate::leg::{LegElastic, LegProperties, Strut, jacobian_row, leg_frame_to_platform};
use crate::math::{Mat3, Mat6, Vec3, Vec6};
use crate::model::Model;

/// Why the legs cannot carry the platform's weight.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PreloadError {
    /// The legs' axes do not span every wrench: the weight cannot be carried by axial forces.
    #[error(
        "the legs' axes cannot carry the platform's weight by axial forces alone (their Jacobian is singular)"
    )]
    SingularJacobian,
}

/// The symmetric part `(A + Aᵀ) / 2`.
fn sym(a: &Mat3) -> Mat3 {
    (a + a.transpose()) * 0.5
}

/// A 6x6 matrix with only its rotation-rotation block.
fn rotation_block(b: &Mat3) -> Mat6 {
    let mut m = Mat6::zeros();
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(b);
    m
}

/// The leg Jacobian `J` at `reference_m`: row `i` is `J_i = [u_iᵀ, (r_i × u_i)ᵀ]`.
fn jacobian(geometry: &Geometry, reference_m: &Vec3) -> Matrix6<f64> {
    let rows: Vec<Vec6> = geometry
        .legs()
        .iter()
        .map(|leg| jacobian_row(leg, reference_m))
        .collect();
    Matrix6::from_fn(|i, j| rows[i][j])
}

/// The leg tensions (N, tension positive) that carry the weight `weight_n` acting at
/// `center_of_mass_m`: the solution of `Σ Tᵢ Jᵢᵀ = [W; r_c × W]` (module doc). Zero without
/// weight.
pub fn weight_tensions_n(
    geometry: &Geometry,
    weight_n: &Vec3,
    center_of_mass_m: &Vec3,
    reference_m: &Vec3,
) -> Result<[f64; LEG_COUNT], PreloadError> {
    let w = *weight_n;
    if w == Vec3::zeros() {
        return Ok([0.0; LEG_COUNT]);
    }
    let moment = (center_of_mass_m - reference_m).cross(&w);
    let wrench = Vec6::new(w.x, w.y, w.z, moment.x, moment.y, moment.z);
    let jt = jacobian(geometry, reference_m).transpose();
    let t = jt
        .lu()
        .solve(&wrench)
        .ok_or(PreloadError::SingularJacobian)?;
    // A nearly singular Jacobian gives tensions that do not balance the weight.
    if (jt * t - wrench).norm() > 1e-9 * wrench.norm() {
        return Err(PreloadError::SingularJacobian);
    }
    Ok(std::array::from_fn(|i| t[i]))
}

/// One leg's geometric stiffness at its platform point in its leg frame: the string term
/// `(T / l) diag(1, 1, 0, 0, 0, 0)` of a straight leg, or, for a beam strut, the consistent
/// beam-column matrix of its chain ([`crate::leg::LegChain::geometric_stiffness_at_platform_point`]).
pub fn leg_geometric_stiffness(props: &LegProperties, length_m: f64, tension_n: f64) -> Mat6 {
    if let LegElastic::Chain(chain) = &props.elastic
        && let Strut::Beam(_) = chain.strut()
    {
        return chain.geometric_stiffness_at_platform_point(
            props.axial.stiffness_n_per_m(length_m),
            length_m,
            tension_n,
        );
    }
    let t = tension_n / length_m;
    Mat6::from_diagonal(&Vec6::new(t, t, 0.0, 0.0, 0.0, 0.0))
}

/// The geometric stiffness `K_G` at `reference_m` (module doc) of legs with axial forces
/// `tensions_n` and of the weight `weight_n` acting at `center_of_mass_m`.
pub fn geometric_stiffness(
    geometry: &Geometry,
    legs: &[LegProperties; LEG_COUNT],
    tensions_n: &[f64; LEG_COUNT],
    weight_n: &Vec3,
    center_of_mass_m: &Vec3,
    reference_m: &Vec3,
) -> Mat6 {
    let o = *reference_m;
    let mut k = Mat6::zeros();
    for ((leg, &t), props) in geometry.legs().iter().zip(tensions_n).zip(legs) {
        let own = leg_geometric_stiffness(props, leg.length_m, t);
        k += leg_frame_to_platform(&own, &leg.frame(), &leg.platform_point_m, &o);
        let r = leg.platform_point_m - o;
        let u = leg.unit;
        k += rotation_block(&((sym(&(u * r.transpose())) - Mat3::identity() * u.dot(&r)) * t));
    }
    let w = *weight_n;
    let rc = center_of_mass_m - o;
    k += rotation_block(&(Mat3::identity() * w.dot(&rc) - sym(&(w * rc.transpose()))));
    (k + k.transpose()) * 0.5
}

impl Model {
    /// The platform's weight `W = m g` (N, platform frame) under the model's gravity.
    pub fn weight_n(&self) -> Vec3 {
        self.gravity_m_per_s2 * self.platform.mass_kg
    }

    /// The leg tensions (N, tension positive) that carry the platform's weight: the solution of
    /// `Σ Tᵢ Jᵢᵀ = [W; r_c × W]` (module doc). Zero without gravity.
    pub fn try_weight_tensions_n(&self) -> Result<[f64; LEG_COUNT], PreloadError> {
        weight_tensions_n(
            &self.geometry,
            &self.weight_n(),
            &self.platform.center_of_mass_m,
            &self.reference_m,
        )
    }

    /// Each leg's axial force at equilibrium (N, tension positive): its preload plus its share
    /// of the weight. A model whose legs cannot carry the weight (which validation refuses)
    /// gets its preloads alone.
    pub fn leg_tensions_n(&self) -> [f64; LEG_COUNT] {
        let weight = self.try_weight_tensions_n().unwrap_or([0.0; LEG_COUNT]);
        std::array::from_fn(|i| self.legs[i].preload_n + weight[i])
    }

    /// The wrench at the reference point (N, N m) that the preloads need from outside the
    /// hexapod: `Σ Tᵢ Jᵢᵀ - [W; r_c × W]` with the weight's tensions removed, i.e. the
    /// preloads' own `Σ Tᵢ,pre Jᵢᵀ`. Zero when every preload is zero.
    pub fn preload_residual_wrench(&self) -> Vec6 {
        let o = self.reference_m;
        self.geometry
            .legs()
            .iter()
            .zip(&self.legs)
            .map(|(leg, p)| jacobian_row(leg, &o) * p.preload_n)
            .sum()
    }

    /// Whether any leg carries an axial force at equilibrium (a preload or the weight).
    pub fn is_loaded(&self) -> bool {
        self.gravity_m_per_s2 != Vec3::zeros() || self.legs.iter().any(|l| l.preload_n != 0.0)
    }

    /// The geometric stiffness `K_G` at the reference point (module doc): zero, exactly, for an
    /// unloaded model.
    pub fn geometric_stiffness(&self) -> Mat6 {
        self.assembled().parts.preload
    }
}

/// How a beam leg is held at its ends for its Euler load: a rigid (clamped) joint in bending
/// holds the end; a spherical or flexure joint counts as pinned (conservative).
pub fn column_ends(base: Rotational, platform: Rotational) -> ColumnEnds {
    match (base == Rotational::Rigid, platform == Rotational::Rigid) {
        (true, true) => ColumnEnds::ClampedClamped,
        (false, false) => ColumnEnds::PinnedPinned,
        _ => ColumnEnds::ClampedPinned,
    }
}

/// The Euler buckling load (N) of leg `i` and its end conditions, for a leg with a beam section.
pub fn buckling_load_n(model: &Model, leg: usize) -> Option<(f64, ColumnEnds)> {
    let LegElastic::Chain(chain) = &model.legs[leg].elastic else {
        return None;
    };
    let Strut::Beam(beam) = chain.strut() else {
        return None;
    };
    let ends = column_ends(chain.base().bending, chain.platform().bending);
    let length = model.geometry.legs()[leg].length_m;
    Some((beam.euler_buckling_load_n(length, ends), ends))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn the_paper_platform_sits_on_six_equal_compressed_legs() {
        let mut model = Model::athena();
        model.gravity_m_per_s2 = Vec3::new(0.0, 0.0, -9.81);
        let t = model.leg_tensions_n();
        // By symmetry each leg carries W / (6 cos γ) in compression.
        let gamma = model.geometry.six_three().unwrap().1.leg_angle_rad;
        for ti in t {
            assert_relative_eq!(ti, -98.1 / (6.0 * gamma.cos()), max_relative = 1e-9);
        }
    }

    #[test]
    fn an_unloaded_model_has_no_geometric_stiffness() {
        assert_eq!(Model::athena().geometric_stiffness(), Mat6::zeros());
    }
}
