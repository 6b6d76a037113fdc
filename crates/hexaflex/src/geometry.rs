//! Hexapod geometry: the paper's 6-3 parameterisation (Section 2, Eqs. 1-6), general
//! attachment points, and each leg's vector, length, unit vector and local frame.
//!
//! # Frames
//!
//! All positions are in the platform frame `{P}` at equilibrium. For the 6-3 layout its origin
//! is the centre of the platform attachment plane, `z` points from the base towards the
//! platform and `x` towards azimuth 0.
//!
//! # The 6-3 parameterisation
//!
//! Given the platform radius `r_P`, base radius `r_B`, base angle `β` (between the two base
//! points of a bipod, seen from the base centre) and leg length `l`:
//!
//! ```text
//! s = 2 r_B sin(β/2)                      bipod base length               (Eq. 1)
//! α = 2 asin((s/2) / l)                   bipod opening at the platform   (Eq. 2)
//! d = sqrt(r_B² - (s/2)²) - r_P           bipod mid-point to platform radius (Eq. 3)
//! h = sqrt((l cos(α/2))² - d²)            height of the platform plane    (Eq. 4)
//! γ = acos(h / l)                         leg angle from the vertical     (Eq. 5)
//! ```
//!
//! Table A1 prints `s = 297 mm`, which is `s/2` (`PAPER-NOTES.md` item 1); the code uses Eq. 1.
//! Platform point `i` sits at radius `r_P`, azimuth `η_i` (`η = 60°, 60°, 180°, 180°, 300°,
//! 300°`) in the plane `z = 0`; base point `i` at radius `r_B`, azimuth `θ_i = η_i ∓ β/2`
//! (minus for legs 1, 3, 5, plus for 2, 4, 6; Eq. 6) in the plane `z = -h`. Every leg then has
//! length exactly `l`.
//!
//! # Leg vectors
//!
//! Leg `i` joins base point `b_i` to platform point `p_i`: `L_i = p_i - b_i`, `l_i = |L_i|`,
//! `u_i = L_i / l_i`. These always come from the points, never from the paper's Eq. 7, which
//! makes every leg radial and loses the tangential component `s / (2l)` that gives the torsion
//! stiffness (`PAPER-NOTES.md` item 2).
//!
//! # The leg frame `{L_i}`
//!
//! `z_L = u_i`; `y_L = (e_z × u_i) / |e_z × u_i|` (horizontal; `e_y` when the leg is vertical);
//! `x_L = y_L × z_L`. For a leg in a radial plane this is exactly Eq. 7's
//! `R_z(θ_i) R_y(γ)`. The rotation [`LegGeometry::frame`] maps `{L_i}` coordinates to `{P}`.

use nalgebra::{Rotation3, Unit};

use crate::math::Vec3;

/// Number of legs of a hexapod.
pub const LEG_COUNT: usize = 6;

/// Platform azimuths `η_i` of the 6-3 layout (rad): legs 1-2, 3-4 and 5-6 share a point.
pub const SIX_THREE_PLATFORM_AZIMUTHS_DEG: [f64; LEG_COUNT] =
    [60.0, 60.0, 180.0, 180.0, 300.0, 300.0];

/// Why a geometry cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GeometryError {
    /// The leg cannot reach from the base circle to the platform circle (Eq. 4 would take the
    /// square root of a negative number, or the platform would lie in the base plane).
    #[error(
        "leg length {length_m} m is too short to span its attachment points ({span_m:.6} m apart in the base plane)"
    )]
    LegTooShort {
        /// The given leg length (m).
        length_m: f64,
        /// The horizontal distance between a leg's base and platform points (m).
        span_m: f64,
    },
    /// The base angle puts the two base points of a bipod on top of each other or beyond the
    /// neighbouring bipod.
    #[error("base angle {base_angle_deg} deg must lie strictly between 0 and 120 deg")]
    BaseAngleOutOfRange {
        /// The given base angle (deg).
        base_angle_deg: f64,
    },
    /// A leg's base and platform points coincide: it has no length and no direction.
    #[error("leg {leg}: base and platform attachment points coincide")]
    CoincidentPoints {
        /// The leg, numbered from 1.
        leg: usize,
    },
}

/// The paper's 6-3 hexapod parameters (Table A1). Lengths in m, angles in rad.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SixThree {
    /// Radius of the platform attachment circle `r_P` (m).
    pub platform_radius_m: f64,
    /// Radius of the base attachment circle `r_B` (m).
    pub base_radius_m: f64,
    /// Angle `β` between the two base points of a bipod, seen from the base centre (rad).
    pub base_angle_rad: f64,
    /// Leg length `l` between attachment points (m).
    pub leg_length_m: f64,
}

/// The derived quantities of Eqs. 1-5.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct SixThreeDerived {
    /// Bipod base length `s` (m), Eq. 1.
    pub bipod_base_length_m: f64,
    /// Bipod opening angle `α` at the platform point (rad), Eq. 2.
    pub bipod_angle_rad: f64,
    /// Distance `d` from the bipod mid-point to the platform radius (m), Eq. 3.
    pub offset_m: f64,
    /// Height `h` of the platform plane above the base plane (m), Eq. 4.
    pub height_m: f64,
    /// Leg angle `γ` from the vertical (rad), Eq. 5.
    pub leg_angle_rad: f64,
}

impl SixThree {
    /// The derived quantities of Eqs. 1-5, or why the parameters describe no hexapod.
    pub fn try_derived(&self) -> Result<SixThreeDerived, GeometryError> {
        let base_angle_deg = self.base_angle_rad.to_degrees();
        if !(self.base_angle_rad > 0.0 && self.base_angle_rad < 120f64.to_radians()) {
            return Err(GeometryError::BaseAngleOutOfRange { base_angle_deg });
        }
        let l = self.leg_length_m;
        let s = 2.0 * self.base_radius_m * (self.base_angle_rad / 2.0).sin();
        let d = (self.base_radius_m.powi(2) - (s / 2.0).powi(2)).sqrt() - self.platform_radius_m;
        let span_m = (d * d + s * s / 4.0).sqrt();
        // Eqs. 2 and 4 are real only when the leg is longer than the horizontal span.
        if l.partial_cmp(&span_m) != Some(std::cmp::Ordering::Greater) {
            return Err(GeometryError::LegTooShort {
                length_m: l,
                span_m,
            });
        }
        let alpha = 2.0 * (s / 2.0 / l).asin();
        let h = ((l * (alpha / 2.0).cos()).powi(2) - d * d).sqrt();
        Ok(SixThreeDerived {
            bipod_base_length_m: s,
            bipod_angle_rad: alpha,
            offset_m: d,
            height_m: h,
            leg_angle_rad: (h / l).acos(),
        })
    }

    /// The twelve attachment points (base, platform) of the 6-3 layout, in `{P}` (Eq. 6).
    pub fn try_points(&self) -> Result<([Vec3; LEG_COUNT], [Vec3; LEG_COUNT]), GeometryError> {
        let derived = self.try_derived()?;
        let half_beta = self.base_angle_rad / 2.0;
        let mut base = [Vec3::zeros(); LEG_COUNT];
        let mut platform = [Vec3::zeros(); LEG_COUNT];
        for i in 0..LEG_COUNT {
            let eta = SIX_THREE_PLATFORM_AZIMUTHS_DEG[i].to_radians();
            // Legs 1, 3, 5 (even index) at η - β/2; legs 2, 4, 6 at η + β/2.
            let theta = if i % 2 == 0 {
                eta - half_beta
            } else {
                eta + half_beta
            };
            base[i] = Vec3::new(
                self.base_radius_m * theta.cos(),
                self.base_radius_m * theta.sin(),
                -derived.height_m,
            );
            platform[i] = Vec3::new(
                self.platform_radius_m * eta.cos(),
                self.platform_radius_m * eta.sin(),
                0.0,
            );
        }
        Ok((base, platform))
    }
}

/// One leg's geometry at a pose: its end points, vector, length, unit vector and frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegGeometry {
    /// Base attachment point `b_i` (m, `{P}`).
    pub base_point_m: Vec3,
    /// Platform attachment point `p_i` (m, `{P}`).
    pub platform_point_m: Vec3,
    /// Leg length `l_i = |p_i - b_i|` (m).
    pub length_m: f64,
    /// Unit vector `u_i` from base point to platform point.
    pub unit: Vec3,
}

impl LegGeometry {
    /// The leg from `base` to `platform`, or `None` when the two points coincide.
    pub fn try_new(base: Vec3, platform: Vec3) -> Option<Self> {
        let vector = platform - base;
        let length_m = vector.norm();
        let scale = base.norm().max(platform.norm()).max(f64::MIN_POSITIVE);
        (length_m > 1e-12 * scale && length_m.is_finite()).then(|| Self {
            base_point_m: base,
            platform_point_m: platform,
            length_m,
            unit: vector / length_m,
        })
    }

    /// The rotation from the leg frame `{L_i}` to the platform frame `{P}` (see the module doc).
    pub fn frame(&self) -> Rotation3<f64> {
        leg_frame(&self.unit)
    }
}

/// The leg frame for a leg along the unit vector `u`: `z_L = u`, `y_L ∝ e_z × u`, `x_L = y_L × z_L`.
pub fn leg_frame(u: &Vec3) -> Rotation3<f64> {
    let z = *u;
    let y = Unit::try_new(Vec3::z().cross(&z), 1e-12).map_or(Vec3::y(), |y| y.into_inner());
    let x = y.cross(&z);
    Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_columns(&[x, y, z]))
}

/// A hexapod's attachment points at equilibrium, with the 6-3 parameters when it was built from
/// them.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    legs: [LegGeometry; LEG_COUNT],
    six_three: Option<(SixThree, SixThreeDerived)>,
}

impl Geometry {
    /// A geometry from six base points and six platform points (m, `{P}`); leg `i` joins
    /// `base[i]` to `platform[i]`.
    pub fn try_from_points(
        base: [Vec3; LEG_COUNT],
        platform: [Vec3; LEG_COUNT],
    ) -> Result<Self, GeometryError> {
        let mut legs = [LegGeometry {
            base_point_m: Vec3::zeros(),
            platform_point_m: Vec3::zeros(),
            length_m: 0.0,
            unit: Vec3::z(),
        }; LEG_COUNT];
        for i in 0..LEG_COUNT {
            legs[i] = LegGeometry::try_new(base[i], platform[i])
                .ok_or(GeometryError::CoincidentPoints { leg: i + 1 })?;
        }
        Ok(Self {
            legs,
            six_three: None,
        })
    }

    /// The paper's 6-3 geometry (Eqs. 1-6).
    pub fn try_six_three(params: SixThree) -> Result<Self, GeometryError> {
        let derived = params.try_derived()?;
        let (base, platform) = params.try_points()?;
        let mut geometry = Self::try_from_points(base, platform)?;
        geometry.six_three = Some((params, derived));
        Ok(geometry)
    }

    /// The six legs, in order.
    pub fn legs(&self) -> &[LegGeometry; LEG_COUNT] {
        &self.legs
    }

    /// The 6-3 parameters and their derived quantities, when the geometry came from them.
    pub fn six_three(&self) -> Option<&(SixThree, SixThreeDerived)> {
        self.six_three.as_ref()
    }

    /// The six base attachment points (m, `{P}`).
    pub fn base_points(&self) -> [Vec3; LEG_COUNT] {
        self.legs.map(|l| l.base_point_m)
    }

    /// The six platform attachment points (m, `{P}`).
    pub fn platform_points(&self) -> [Vec3; LEG_COUNT] {
        self.legs.map(|l| l.platform_point_m)
    }

    /// A length that sets the scale of the mechanism: the largest distance of an attachment
    /// point from `reference` (m). Used to compare rotational and translational stiffness.
    pub fn length_scale_m(&self, reference: &Vec3) -> f64 {
        self.legs
            .iter()
            .flat_map(|l| [l.base_point_m, l.platform_point_m])
            .map(|p| (p - reference).norm())
            .fold(0.0, f64::max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn athena() -> SixThree {
        SixThree {
            platform_radius_m: 1.2,
            base_radius_m: 1.32,
            base_angle_rad: 26f64.to_radians(),
            leg_length_m: 0.685,
        }
    }

    #[test]
    fn derived_quantities_match_the_paper_notes() {
        let d = athena().try_derived().unwrap();
        assert_relative_eq!(d.bipod_base_length_m, 0.593871, max_relative = 1e-6);
        assert_relative_eq!(d.bipod_angle_rad.to_degrees(), 51.3775, max_relative = 1e-6);
        assert_relative_eq!(d.offset_m, 0.0861685, max_relative = 1e-6);
        assert_relative_eq!(d.height_m, 0.6112523, max_relative = 1e-6);
        assert_relative_eq!(d.leg_angle_rad.to_degrees(), 26.8313, max_relative = 1e-5);
    }

    #[test]
    fn every_six_three_leg_has_the_given_length() {
        let g = Geometry::try_six_three(athena()).unwrap();
        for leg in g.legs() {
            assert_relative_eq!(leg.length_m, 0.685, max_relative = 1e-14);
        }
    }

    #[test]
    fn leg_frame_is_eq7_for_a_radial_leg() {
        let gamma = 0.4_f64;
        let theta = 1.1_f64;
        let u = Vec3::new(
            gamma.sin() * theta.cos(),
            gamma.sin() * theta.sin(),
            gamma.cos(),
        );
        let eq7 = Rotation3::from_axis_angle(&Vec3::z_axis(), theta)
            * Rotation3::from_axis_angle(&Vec3::y_axis(), gamma);
        assert_relative_eq!(leg_frame(&u).matrix(), eq7.matrix(), epsilon = 1e-14);
    }

    #[test]
    fn leg_frame_is_a_proper_rotation_even_for_a_vertical_leg() {
        for u in [Vec3::z(), -Vec3::z(), Vec3::new(0.3, -0.2, 0.9).normalize()] {
            let r = leg_frame(&u);
            assert_relative_eq!(
                r.matrix().transpose() * r.matrix(),
                nalgebra::Matrix3::identity(),
                epsilon = 1e-14
            );
            assert_relative_eq!(r.matrix().determinant(), 1.0, epsilon = 1e-14);
            assert_relative_eq!(r * Vec3::z(), u, epsilon = 1e-14);
        }
    }

    #[test]
    fn a_leg_shorter_than_its_span_is_rejected() {
        let mut p = athena();
        p.leg_length_m = 0.2;
        assert!(matches!(
            p.try_derived(),
            Err(GeometryError::LegTooShort { .. })
        ));
    }

    #[test]
    fn coincident_points_are_rejected() {
        let (base, mut platform) = athena().try_points().unwrap();
        platform[3] = base[3];
        assert_eq!(
            Geometry::try_from_points(base, platform),
            Err(GeometryError::CoincidentPoints { leg: 4 })
        );
    }
}
