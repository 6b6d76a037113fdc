//! The model file's schema, exactly as written in TOML (SI units). Every table denies unknown
//! keys. Values here are unchecked; [`crate::Model::try_from_file`] turns them into a [`crate::Model`].

use serde::{Deserialize, Serialize};

use crate::model::Distribution;

/// A whole model file.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// A human-readable name for the model.
    pub name: Option<String>,
    /// The attachment points.
    pub geometry: GeometryTable,
    /// The legs' properties.
    pub legs: LegTable,
    /// The moving platform's inertia.
    pub platform: PlatformTable,
    /// Where `K` and `M` are expressed.
    #[serde(default)]
    pub reference: ReferenceTable,
    /// The body the legs stand on: fixed (default) or free (a spacecraft main body).
    #[serde(default)]
    pub base: BaseTable,
    /// Manufacturing tolerances for Monte Carlo (one standard deviation each).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerances: Option<TolerancesTable>,
    /// Flexible appendages (solar arrays, antennas) on a free main body, as cantilevered modal
    /// data.
    #[serde(default)]
    pub appendages: Vec<AppendageTable>,
    /// Design requirements checked by `hexaflex check`.
    pub requirements: Option<RequirementsTable>,
    /// The environment: gravity for a ground test (default: none, as in orbit).
    #[serde(default)]
    pub environment: EnvironmentTable,
    /// Modal damping of the hexapod's modes (default: none).
    #[serde(default)]
    pub damping: DampingTable,
}

/// How the attachment points are given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum GeometryKind {
    /// The paper's 6-3 parameters.
    SixThree,
    /// Six explicit base points and six platform points.
    Points,
}

/// `[geometry]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GeometryTable {
    /// `"six-three"` or `"points"`.
    pub kind: GeometryKind,
    /// `r_P` (m), six-three.
    pub platform_radius: Option<f64>,
    /// `r_B` (m), six-three.
    pub base_radius: Option<f64>,
    /// `β` (deg), six-three.
    pub base_angle_deg: Option<f64>,
    /// `l` (m), six-three.
    pub leg_length: Option<f64>,
    /// Six `[x, y, z]` base points (m, platform frame at equilibrium), points.
    pub base_points: Option<Vec<[f64; 3]>>,
    /// Six `[x, y, z]` platform points (m, platform frame at equilibrium), points.
    pub platform_points: Option<Vec<[f64; 3]>>,
}

/// How a leg's stiffness is given.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum LegKind {
    /// `stiffness` (N/m) given directly.
    Axial,
    /// `youngs_modulus` (Pa) and `cross_section` (m²): `k = E A / l`; with a bending section,
    /// a full beam.
    Beam,
    /// The whole leg's 6x6 `matrix` at `matrix_point`.
    Matrix,
    /// The leg's finite-element `modal_summary` file (Section 3.3.1).
    ModalSummary,
}

/// Which beam theory (`legs.beam_theory`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BeamTheoryName {
    /// Euler-Bernoulli: no shear deformation.
    EulerBernoulli,
    /// Timoshenko: with shear deformation.
    Timoshenko,
}

/// A named cross-section whose properties follow from its area (`legs.section`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum SectionName {
    /// A solid circle: `I = A² / (4π)`, `J = A² / (2π)`, Cowper's shear coefficient.
    SolidCircle,
}

/// How the leg ends are held (`legs.end_conditions`): base end first.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum EndConditionsName {
    /// Spherical joints at both ends.
    Pinned,
    /// Rigid connections at both ends.
    Clamped,
    /// Clamped at the base, spherical at the platform.
    ClampedPinned,
    /// Spherical at the base, clamped at the platform.
    PinnedClamped,
}

/// `[legs.joints]`: flexure joints (N m/rad). A key that is absent follows the end condition.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct JointsTable {
    /// Base joint, about `x_L` and `y_L` (N m/rad).
    pub base_bending_stiffness: Option<f64>,
    /// Base joint, about `z_L` (N m/rad).
    pub base_torsion_stiffness: Option<f64>,
    /// Platform joint, about `x_L` and `y_L` (N m/rad).
    pub platform_bending_stiffness: Option<f64>,
    /// Platform joint, about `z_L` (N m/rad).
    pub platform_torsion_stiffness: Option<f64>,
}

/// `[legs]`, and each entry of `legs.per_leg` (which may not nest another `per_leg`).
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LegTable {
    /// `"axial"` or `"beam"`.
    pub kind: Option<LegKind>,
    /// Axial stiffness (N/m).
    pub stiffness: Option<f64>,
    /// Young's modulus `E` (Pa).
    pub youngs_modulus: Option<f64>,
    /// Cross-section area `A` (m²).
    pub cross_section: Option<f64>,
    /// Axial damper coefficient `c` (N s/m). Default 0.
    pub damping: Option<f64>,
    /// Axial preload `T` at equilibrium (N, tension positive). Default 0.
    pub preload: Option<f64>,
    /// The strut's mass (`[legs.strut]`): its small-motion mass matrix joins `M` (`--massless-legs` drops it). Default: massless.
    pub strut: Option<StrutTable>,
    /// `[min, max]` change of the leg's length from its home length (m; shortening negative).
    /// Default: no stroke limit.
    pub stroke: Option<[f64; 2]>,
    /// Largest angle between the leg and its home direction at the base joint (deg).
    /// Default: no limit.
    pub max_base_joint_angle_deg: Option<f64>,
    /// Largest angle between the leg and its home direction at the platform joint (deg).
    /// Default: no limit.
    pub max_platform_joint_angle_deg: Option<f64>,
    /// Hysteretic loss factor `η` of the leg. Default 0.
    pub loss_factor: Option<f64>,
    /// Shear modulus `G` (Pa) of a beam leg (or `poissons_ratio`).
    pub shear_modulus: Option<f64>,
    /// Poisson's ratio `ν` of a beam leg: `G = E / (2 (1 + ν))`.
    pub poissons_ratio: Option<f64>,
    /// Second moment of area about `x_L` (m⁴).
    pub second_moment_x: Option<f64>,
    /// Second moment of area about `y_L` (m⁴).
    pub second_moment_y: Option<f64>,
    /// Torsion constant `J` (m⁴).
    pub torsion_constant: Option<f64>,
    /// A named section deriving `I_x`, `I_y`, `J` from `cross_section`.
    pub section: Option<SectionName>,
    /// `"euler-bernoulli"` (default) or `"timoshenko"`.
    pub beam_theory: Option<BeamTheoryName>,
    /// Timoshenko shear coefficient `κ`.
    pub shear_coefficient: Option<f64>,
    /// How the leg ends are held where no flexure is given.
    pub end_conditions: Option<EndConditionsName>,
    /// Flexure joints.
    pub joints: Option<JointsTable>,
    /// The whole leg's 6x6 stiffness in leg axes (SI units).
    pub matrix: Option<[[f64; 6]; 6]>,
    /// Where `matrix` is given (m, leg axes, relative to the platform point). Default: the
    /// platform point.
    pub matrix_point: Option<[f64; 3]>,
    /// Path of the leg's modal summary (TOML), relative to the model file.
    pub modal_summary: Option<String>,
    /// Six per-leg overrides of the keys above.
    pub per_leg: Option<Vec<LegTable>>,
}

/// `[legs.strut]` (or `strut` in a `per_leg` entry, which replaces the shared one whole): either
/// the default mass model with `mass` or `mass_ratio`, or two general bodies `lower` and `upper`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StrutTable {
    /// Each strut's mass (kg), both bodies together, in the default mass model.
    pub mass: Option<f64>,
    /// Each strut's mass as a fraction of the platform's, in `(0, 1]`.
    pub mass_ratio: Option<f64>,
    /// The lower body (on the universal joint at the base point).
    pub lower: Option<StrutBodyTable>,
    /// The upper body (on the spherical joint at the platform point).
    pub upper: Option<StrutBodyTable>,
}

/// One strut body, in the leg frame (`z` along the leg from the base point to the platform point).
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StrutBodyTable {
    /// Mass (kg).
    pub mass: f64,
    /// Inertia tensor about the body's centre of mass, leg-frame axes (kg m²).
    pub inertia: [[f64; 3]; 3],
    /// Centre of mass from the body's joint, leg-frame axes (m).
    pub center_of_mass: [f64; 3],
}

/// `[platform]`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PlatformTable {
    /// Mass (kg).
    pub mass: f64,
    /// Inertia tensor about the centre of mass, platform axes (kg m²).
    pub inertia: [[f64; 3]; 3],
    /// Centre of mass (m, platform frame). Default: the origin.
    #[serde(default)]
    pub center_of_mass: [f64; 3],
}

/// `[reference]`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct ReferenceTable {
    /// The point where `K` and `M` are expressed (m, platform frame). Default: the origin.
    #[serde(default)]
    pub point: [f64; 3],
}

/// How the base moves.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum BaseKind {
    /// The base is fixed (ground, or a test rig).
    #[default]
    Fixed,
    /// The base is a free rigid body (a spacecraft main body).
    Free,
}

/// `[base]`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct BaseTable {
    /// `"fixed"` (default) or `"free"`.
    #[serde(default)]
    pub kind: BaseKind,
    /// Mass (kg), free base.
    pub mass: Option<f64>,
    /// Inertia tensor about its centre of mass, platform axes (kg m²), free base.
    pub inertia: Option<[[f64; 3]; 3]>,
    /// Centre of mass (m, platform frame at equilibrium), free base. Default: the origin.
    pub center_of_mass: Option<[f64; 3]>,
}

/// `[tolerances]`: one standard deviation of each manufacturing error (see
/// [`crate::model::Tolerances`]). Absent keys are exact (zero).
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct TolerancesTable {
    /// Relative error of each leg's axial stiffness.
    pub leg_stiffness_rel: Option<f64>,
    /// Error of each coordinate of each attachment point (m).
    pub attachment_point_m: Option<f64>,
    /// Error of each leg's length (m).
    pub leg_length_m: Option<f64>,
    /// Relative error of the platform mass.
    pub mass_rel: Option<f64>,
    /// Relative error of each entry of the platform's inertia tensor.
    pub inertia_rel: Option<f64>,
    /// Error of each coordinate of the platform's centre of mass (m).
    pub center_of_mass_m: Option<f64>,
    /// Relative error of each leg's bending term (beam bending, shear and torsion; the
    /// non-axial part of a leg matrix).
    pub bending_stiffness_rel: Option<f64>,
    /// Relative error of each leg's flexure-joint term.
    pub joint_stiffness_rel: Option<f64>,
    /// Relative error of each strut's mass and inertia.
    pub strut_mass_rel: Option<f64>,
    /// Error of each leg's preload (N).
    pub preload_n: Option<f64>,
    /// `"normal"` (default) or `"uniform"`.
    pub distribution: Option<Distribution>,
}

/// One `[[appendages]]` entry: a flexible appendage cantilevered on the main body.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct AppendageTable {
    /// A label (default `appendage<k>`, numbered from 1 in file order, so DOF names stay
    /// unique).
    pub name: Option<String>,
    /// Where the appendage is clamped to the main body (m, platform frame at equilibrium).
    pub attachment_point: [f64; 3],
    /// Cantilevered natural frequencies (Hz), one per mode.
    pub frequencies_hz: Vec<f64>,
    /// Modal damping ratios, one per mode. Default: 0 (undamped: no damping is assumed that the
    /// data does not give, which also keeps resonance peaks conservative).
    pub damping_ratios: Option<Vec<f64>>,
    /// The 6xN participation matrix `L` at the attachment point, platform axes: six rows
    /// (`x, y, z, rx, ry, rz`) of N entries.
    pub participation: Vec<Vec<f64>>,
}

/// `[requirements]`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct RequirementsTable {
    /// Lowest acceptable first natural frequency of the hexapod on a hard-mounted base (Hz).
    pub min_first_frequency_hz: Option<f64>,
    /// Largest acceptable axial leg force under the quasi-static load (N).
    pub max_leg_force_n: Option<f64>,
    /// Largest acceptable elastic leg length change under the quasi-static load (m).
    pub max_leg_deflection_m: Option<f64>,
    /// Quasi-static acceleration of the base (m/s^2, platform axes). Default: none.
    pub quasi_static_acceleration: Option<[f64; 3]>,
    /// Quasi-static external wrench on the platform at the reference point (N, N m).
    /// Default: none.
    pub quasi_static_wrench: Option<[f64; 6]>,
    /// Smallest acceptable distance between a hexapod mode and an appendage mode of the
    /// free-floating spacecraft (Hz).
    pub min_mode_separation_hz: Option<f64>,
}

/// `[environment]`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct EnvironmentTable {
    /// Gravity (m/s², platform frame). Default: zero, as in orbit.
    #[serde(default)]
    pub gravity: [f64; 3],
}

/// `[damping]`.
#[derive(Debug, Clone, Default, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DampingTable {
    /// Damping ratios of the six hexapod modes (fixed base, ascending undamped frequency),
    /// each in `[0, 1)`.
    pub modal_ratios: Option<Vec<f64>>,
}
