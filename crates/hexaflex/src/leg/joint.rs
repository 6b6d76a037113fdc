//! A leg's end joints: rigid (clamped), spherical (pinned) or flexure joints with rotational
//! stiffness about the two bending axes and in torsion.
//!
//! # Model
//!
//! A joint sits at an attachment point (base point or platform point), between the strut and
//! the body. It is rigid in translation and, about the leg frame's axes, has a rotational
//! stiffness `k_b` about `x_L` and `y_L` (bending, the same about both axes, as for an
//! axisymmetric flexure) and `k_t` about `z_L` (torsion), in N m/rad. Each is one of:
//!
//! * rigid (a clamped end: the joint transmits the moment, no relative rotation),
//! * a spring of stiffness `k ≥ 0` (a flexure; `k = 0` is an ideal spherical joint).
//!
//! Joints combine in series with the strut along the leg ([`super::chain`]). The paper's leg is
//! an axial strut between two spherical joints.

/// One rotational degree of freedom of a joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rotational {
    /// No relative rotation: the joint transmits the moment (a clamped end).
    Rigid,
    /// A rotational spring (N m/rad); `0` is a free rotation (an ideal spherical joint).
    Spring {
        /// Rotational stiffness (N m/rad), `≥ 0`.
        n_m_per_rad: f64,
    },
}

impl Rotational {
    /// A free rotation (stiffness 0).
    pub const FREE: Self = Self::Spring { n_m_per_rad: 0.0 };

    /// Whether the rotation is free (a spring of stiffness 0).
    pub fn is_free(&self) -> bool {
        matches!(self, Self::Spring { n_m_per_rad } if *n_m_per_rad == 0.0)
    }

    /// A spring with positive stiffness becomes free: the joint without its flexure.
    pub fn without_flexure(self) -> Self {
        match self {
            Self::Rigid => Self::Rigid,
            Self::Spring { .. } => Self::FREE,
        }
    }
}

/// A joint at one end of a leg: bending about `x_L` and `y_L`, torsion about `z_L`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Joint {
    /// Rotation about `x_L` and `y_L`.
    pub bending: Rotational,
    /// Rotation about `z_L`.
    pub torsion: Rotational,
}

impl Joint {
    /// An ideal spherical joint: free in every rotation (a pinned end).
    pub const SPHERICAL: Self = Self {
        bending: Rotational::FREE,
        torsion: Rotational::FREE,
    };

    /// A rigid connection (a clamped end).
    pub const RIGID: Self = Self {
        bending: Rotational::Rigid,
        torsion: Rotational::Rigid,
    };

    /// The joint of an end condition.
    pub fn of(end: EndCondition) -> Self {
        match end {
            EndCondition::Pinned => Self::SPHERICAL,
            EndCondition::Clamped => Self::RIGID,
        }
    }

    /// The joint with every flexure removed (springs become free rotations, rigid stays).
    pub fn without_flexure(self) -> Self {
        Self {
            bending: self.bending.without_flexure(),
            torsion: self.torsion.without_flexure(),
        }
    }

    /// Whether the joint is rigid in bending (a clamped end for buckling).
    pub fn is_clamped_in_bending(&self) -> bool {
        self.bending == Rotational::Rigid
    }

    /// Whether the joint has a flexure (a spring of positive stiffness).
    pub fn has_flexure(&self) -> bool {
        [self.bending, self.torsion]
            .iter()
            .any(|r| matches!(r, Rotational::Spring { n_m_per_rad } if *n_m_per_rad > 0.0))
    }
}

/// How a leg end is held when no flexure is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EndCondition {
    /// A spherical joint: free in every rotation.
    Pinned,
    /// A rigid connection.
    Clamped,
}

impl EndCondition {
    /// `"pinned"` or `"clamped"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Pinned => "pinned",
            Self::Clamped => "clamped",
        }
    }
}
