//! Leg stroke and joint angle limits, and the check of a posed hexapod against them.
//!
//! # Definitions
//!
//! * **Stroke**: the change of leg `i`'s length from its home length, `Δlᵢ = lᵢ - lᵢ⁰` (m,
//!   shortening negative), must lie in `[min, max]` (model key `legs.stroke = [min_m, max_m]`;
//!   the home pose is inside, `min ≤ 0 ≤ max`).
//! * **Joint angles**: a joint is mounted along its leg's home direction `uᵢ⁰`. The base joint
//!   turns with the base, so its angle is the angle between the leg's direction in the base
//!   (home `{P}`) axes and `uᵢ⁰`; the platform joint turns with the platform, so its angle is
//!   the angle between the leg's direction in the displaced platform axes `{P'}` and `uᵢ⁰`. Each
//!   angle is computed as `atan2(|a × b|, a · b)`, accurate at small angles (unlike `acos`).
//!
//! A limit that the model file does not give is no limit: a bound cannot be invented.

use crate::geometry::{Geometry, LEG_COUNT};
use crate::math::{Mat3, Vec3};

/// One leg's limits. `None` means unlimited.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct LegLimits {
    /// `(min, max)` change of the leg's length from its home length (m).
    pub stroke_m: Option<(f64, f64)>,
    /// Largest base-joint angle (rad).
    pub max_base_joint_angle_rad: Option<f64>,
    /// Largest platform-joint angle (rad).
    pub max_platform_joint_angle_rad: Option<f64>,
}

/// Which end of a leg a joint is at.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum JointEnd {
    /// On the base.
    Base,
    /// On the platform.
    Platform,
}

impl std::fmt::Display for JointEnd {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Self::Base => "base",
            Self::Platform => "platform",
        })
    }
}

/// A limit that a pose breaks.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LimitViolation {
    /// A leg would leave its stroke.
    #[error(
        "leg {leg} beyond its stroke: length change {change_m:.6e} m outside [{min_m}, {max_m}] m (length {length_m:.6} m)"
    )]
    Stroke {
        /// The leg, from 1.
        leg: usize,
        /// The commanded length (m).
        length_m: f64,
        /// Its change from the home length (m).
        change_m: f64,
        /// The stroke's lower end (m).
        min_m: f64,
        /// The stroke's upper end (m).
        max_m: f64,
    },
    /// A joint would turn beyond its limit.
    #[error("leg {leg}: {end} joint angle {angle_deg:.4} deg beyond its limit {max_deg} deg")]
    JointAngle {
        /// The leg, from 1.
        leg: usize,
        /// Which joint.
        end: JointEnd,
        /// The joint's angle (deg).
        angle_deg: f64,
        /// The limit (deg).
        max_deg: f64,
    },
}

/// The joint angles of every leg at a pose (rad).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointAngles {
    /// Base joints (rad).
    pub base_rad: [f64; LEG_COUNT],
    /// Platform joints (rad).
    pub platform_rad: [f64; LEG_COUNT],
}

/// The angle between two vectors, `atan2(|a × b|, a · b)` (rad).
pub fn angle_between(a: &Vec3, b: &Vec3) -> f64 {
    a.cross(b).norm().atan2(a.dot(b))
}

/// The joint angles of a posed hexapod: `home` is the geometry at equilibrium, `posed` the same
/// legs in the displaced platform frame `{P'}`, `rotation` the platform's rotation (maps `{P'}`
/// axes to `{P}` axes).
pub fn joint_angles(home: &Geometry, posed: &Geometry, rotation: &Mat3) -> JointAngles {
    let mut out = JointAngles {
        base_rad: [0.0; LEG_COUNT],
        platform_rad: [0.0; LEG_COUNT],
    };
    for (i, (h, p)) in home.legs().iter().zip(posed.legs()).enumerate() {
        out.platform_rad[i] = angle_between(&p.unit, &h.unit);
        out.base_rad[i] = angle_between(&(rotation * p.unit), &h.unit);
    }
    out
}

/// Checks a posed hexapod's leg lengths and joint angles against the limits; the first
/// violation in leg order (stroke, then base joint, then platform joint) is returned.
pub fn check_limits(
    limits: &[LegLimits; LEG_COUNT],
    home: &Geometry,
    posed: &Geometry,
    angles: &JointAngles,
) -> Result<(), LimitViolation> {
    for (i, lim) in limits.iter().enumerate() {
        let length_m = posed.legs()[i].length_m;
        let change_m = length_m - home.legs()[i].length_m;
        if let Some((min_m, max_m)) = lim.stroke_m
            && !(min_m..=max_m).contains(&change_m)
        {
            return Err(LimitViolation::Stroke {
                leg: i + 1,
                length_m,
                change_m,
                min_m,
                max_m,
            });
        }
        for (end, angle, max) in [
            (
                JointEnd::Base,
                angles.base_rad[i],
                lim.max_base_joint_angle_rad,
            ),
            (
                JointEnd::Platform,
                angles.platform_rad[i],
                lim.max_platform_joint_angle_rad,
            ),
        ] {
            if let Some(max) = max
                && angle > max
            {
                return Err(LimitViolation::JointAngle {
                    leg: i + 1,
                    end,
                    angle_deg: angle.to_degrees(),
                    max_deg: max.to_degrees(),
                });
            }
        }
    }
    Ok(())
}

/// Checks six leg lengths (m) against the strokes alone (used before forward kinematics).
pub fn check_stroke(
    limits: &[LegLimits; LEG_COUNT],
    home: &Geometry,
    lengths_m: &[f64; LEG_COUNT],
) -> Result<(), LimitViolation> {
    for (i, lim) in limits.iter().enumerate() {
        let change_m = lengths_m[i] - home.legs()[i].length_m;
        if let Some((min_m, max_m)) = lim.stroke_m
            && !(min_m..=max_m).contains(&change_m)
        {
            return Err(LimitViolation::Stroke {
                leg: i + 1,
                length_m: lengths_m[i],
                change_m,
                min_m,
                max_m,
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_angles_are_accurate() {
        let a = Vec3::new(1.0, 0.0, 0.0);
        let t = 1e-9_f64;
        let b = Vec3::new(t.cos(), t.sin(), 0.0);
        assert!((angle_between(&a, &b) - t).abs() < 1e-22);
    }
}
