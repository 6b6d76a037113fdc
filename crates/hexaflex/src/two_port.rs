//! The hexapod as a two-port stiffness element: the 12x12 matrix linking the base's and the
//! platform's twists, each at its own reference point, for use as a link in another multibody
//! tool.
//!
//! # Model
//!
//! DOFs `[x_P; x_B]`: the platform's twist at the model's reference point `o` and the base's
//! twist at the base reference point `o_B` (by default the centroid of the base attachment
//! points), both in the platform axes `{P}` at equilibrium, DOF order `[x, y, z, rx, ry, rz]`
//! each. Leg `i` lengthens by `Jᵢ(o) x_P - Jᵢ(o_B) x_B` (`Jᵢ(q) = [uᵢᵀ, ((pᵢ - q) × uᵢ)ᵀ]`; the
//! base end moves with the base, and `(bᵢ - q) × uᵢ = (pᵢ - q) × uᵢ` since `pᵢ - bᵢ ∥ uᵢ`), so
//!
//! ```text
//! K₂ = Σᵢ kᵢ gᵢ gᵢᵀ,   gᵢ = [Jᵢ(o)ᵀ; -Jᵢ(o_B)ᵀ]
//!    = Gᵀ [[K, -K], [-K, K]] G,       G = diag(I, T(o - o_B))
//! ```
//!
//! with `K` the core model's stiffness at `o` and `T` the twist transport
//! ([`crate::math::transport`]): the base's twist at `o` is `T(o - o_B)` times its twist at
//! `o_B`. `K₂` is symmetric and positive semi-definite; its null space is the six rigid motions
//! of the pair. `w = K₂ x` gives the wrenches (force; moment about each port's own point) to
//! apply to the platform and to the base to hold them displaced by `x`.

use nalgebra::DMatrix;

use crate::dof::rigid_names;
use crate::geometry::Geometry;
use crate::math::{Mat6, Vec3, to_dynamic, transport};
use crate::model::Model;

/// The hexapod's 12x12 two-port stiffness.
#[derive(Debug, Clone, PartialEq)]
pub struct TwoPortStiffness {
    /// `K₂` (SI units), DOFs `[x_P; x_B]`.
    pub matrix: DMatrix<f64>,
    /// The platform port's reference point `o` (m, `{P}`).
    pub platform_reference_m: Vec3,
    /// The base port's reference point `o_B` (m, `{P}`).
    pub base_reference_m: Vec3,
    /// The DOF names: `x, ..., rz, base_x, ..., base_rz`.
    pub dofs: Vec<String>,
}

/// The centroid of the base attachment points (m, `{P}`), the default base reference point: the
/// centre of the base's attachment pattern, where an interface frame is usually placed.
pub fn base_centroid_m(geometry: &Geometry) -> Vec3 {
    geometry.base_points().iter().sum::<Vec3>() / geometry.base_points().len() as f64
}

impl TwoPortStiffness {
    /// The model's two-port stiffness with the base port at `base_reference_m`.
    pub fn new(model: &Model, base_reference_m: &Vec3) -> Self {
        let matrix = two_port_of(
            &model.stiffness().matrix,
            &model.reference_m,
            base_reference_m,
        );
        Self {
            matrix,
            platform_reference_m: model.reference_m,
            base_reference_m: *base_reference_m,
            dofs: rigid_names(true).collect(),
        }
    }
}

/// A link matrix `A` known at `o` (the legs' stiffness or damping), as the 12x12 two-port
/// `Gᵀ [[A, -A], [-A, A]] G`, `G = diag(I, T(o - o_B))`, of the module doc.
pub fn two_port_of(link_at_o: &Mat6, o: &Vec3, base_reference_m: &Vec3) -> DMatrix<f64> {
    let a = to_dynamic(link_at_o);
    let mut link = DMatrix::zeros(12, 12);
    link.view_mut((0, 0), (6, 6)).copy_from(&a);
    link.view_mut((6, 6), (6, 6)).copy_from(&a);
    link.view_mut((0, 6), (6, 6)).copy_from(&(-&a));
    link.view_mut((6, 0), (6, 6)).copy_from(&(-&a));
    at_ports(&link, o, base_reference_m)
}

/// A 12x12 matrix in the twists `[x_P; x_B]` both at `o` expressed with the base's twist at its
/// own point `o_B`: `Gᵀ A G`, `G = diag(I, T(o - o_B))`.
pub fn at_ports(a_at_o: &DMatrix<f64>, o: &Vec3, base_reference_m: &Vec3) -> DMatrix<f64> {
    let mut g = DMatrix::identity(12, 12);
    g.view_mut((6, 6), (6, 6))
        .copy_from(&to_dynamic(&transport(&(o - base_reference_m))));
    g.transpose() * a_at_o * g
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::Vec6;

    #[test]
    fn the_two_port_is_the_sum_over_legs_at_two_points() {
        let model = Model::athena();
        let ob = Vec3::new(0.05, -0.1, -0.6);
        let two = TwoPortStiffness::new(&model, &ob);
        let k = model.axial_stiffnesses_n_per_m();
        let mut direct = DMatrix::zeros(12, 12);
        for (i, leg) in model.geometry.legs().iter().enumerate() {
            let u = leg.unit;
            let mp = (leg.platform_point_m - model.reference_m).cross(&u);
            let mb = (leg.base_point_m - ob).cross(&u);
            let row = DMatrix::from_row_slice(
                1,
                12,
                &[
                    u.x, u.y, u.z, mp.x, mp.y, mp.z, -u.x, -u.y, -u.z, -mb.x, -mb.y, -mb.z,
                ],
            );
            direct += k[i] * row.transpose() * row;
        }
        let rel = (&two.matrix - &direct).amax() / direct.amax();
        assert!(rel < 1e-14, "{rel}");
        // A rigid motion of the pair stretches no leg.
        let theta = Vec3::new(0.01, -0.02, 0.03);
        let xp = Vec6::new(0.0, 0.0, 0.0, theta.x, theta.y, theta.z);
        // The same rotation about o, seen at o_B: δ_B = θ × (o_B - o).
        let d = theta.cross(&(ob - model.reference_m));
        let xb = Vec6::new(d.x, d.y, d.z, theta.x, theta.y, theta.z);
        let x = DMatrix::from_iterator(12, 1, xp.iter().chain(xb.iter()).copied());
        assert!((&two.matrix * x).amax() < 1e-9 * two.matrix.amax());
    }
}
