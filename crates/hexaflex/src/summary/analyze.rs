//! `hexaflex analyze --json`: the core model of a hexapod (geometry, `K`, `M`, modes, the
//! Table A2 oscillations, the legs' physics, what each part adds to the frequencies, the 1 g
//! ground test, damping), with its units.

use serde::Serialize;

use super::SummaryError;
use crate::contributions::{FrequencyContributions, frequency_contributions};
use crate::damping::DampedMode;
use crate::dof::{DOF_NAMES, LOAD_NAMES};
use crate::ground_test::gravity_effect;
use crate::leg::beam::BeamTheory;
use crate::leg::joint::{Joint, Rotational};
use crate::leg::{LegElastic, LegProperties, ModalProvenance, Strut};
use crate::load::Loaded;
use crate::math::Mat6;
use crate::preload::buckling_load_n;
use crate::response::Term;
use crate::{Analysis, Model};

/// The modal analysis of `loaded`'s model with Table A2 impulses of `impulse` (N s, N m s), and
/// its summary.
pub fn analyze(loaded: &Loaded, impulse: f64) -> Result<(Analysis, Report), SummaryError> {
    let analysis = Analysis::try_new(&loaded.model, impulse)
        .map_err(|e| SummaryError::context("modal analysis", &e))?;
    let report = Report::try_new(loaded, &analysis, impulse)?;
    Ok((analysis, report))
}

/// The JSON shape of `analyze --json`.
#[derive(Debug, Clone, Serialize)]
pub struct Report {
    pub name: String,
    pub source: String,
    /// What the linear model includes.
    pub physics: Vec<&'static str>,
    pub units: Units,
    pub reference_point: [f64; 3],
    pub geometry: GeometryReport,
    pub leg_stiffness_n_per_m: [f64; 6],
    pub stiffness: [[f64; 6]; 6],
    pub mass_matrix: [[f64; 6]; 6],
    /// The model's natural frequencies (Hz), ascending: with a free base, the whole model's
    /// flexible modes (the hexapod between the platform and the free base, with the
    /// appendages; its rigid-body modes left out), else the platform's six on its legs.
    pub frequencies_hz: Vec<f64>,
    /// The hexapod's frequencies with massless struts (the paper's equivalent model), when the
    /// struts have mass (on a held base, with a free base).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub massless_leg_frequencies_hz: Option<Vec<f64>>,
    /// The DOFs of `mode_shapes`: the platform's six, then with a free base the base's and the
    /// appendages' modal coordinates.
    pub dofs: Vec<String>,
    /// Mass-normalised shapes of the `frequencies_hz` modes, one vector per mode in `dofs`
    /// order.
    pub mode_shapes: Vec<Vec<f64>>,
    /// With a free base: the rigid-body modes of the whole model that `frequencies_hz` leaves
    /// out.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub rigid_body_modes: Option<usize>,
    /// With a free base: the hexapod with its base held, which `stiffness`, `mass_matrix`,
    /// `impulse_responses`, `frequency_contributions`, `damping_matrix` and `damped_modes`
    /// describe (the paper's equivalent model of the mechanism itself).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub held_base: Option<HeldBaseReport>,
    pub impulse_responses: Vec<ImpulseReport>,
    /// Each leg's model beyond the axial term, its axial force, damper and loss factor.
    pub leg_physics: Vec<LegReport>,
    /// The frequencies of the axial terms alone and what bending, joints and preload add.
    pub frequency_contributions: FrequencyContributions,
    /// The 1 g ground test against 0 g flight, with gravity.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gravity: Option<GravityReport>,
    /// `C` at the reference point, when the model is damped.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damping_matrix: Option<[[f64; 6]; 6]>,
    /// The damped modes in the order of the natural frequencies, when the model is damped.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub damped_modes: Option<Vec<DampedMode>>,
}

/// The hexapod on a held base, in a free-base model's report.
#[derive(Debug, Clone, Serialize)]
pub struct HeldBaseReport {
    pub frequencies_hz: Vec<f64>,
    /// Mass-normalised, one vector per mode in the platform's DOF order.
    pub mode_shapes: Vec<Vec<f64>>,
}

#[derive(Debug, Clone, Serialize)]
pub struct LegReport {
    pub model: String,
    pub axial_stiffness_n_per_m: f64,
    pub tension_n: f64,
    pub damping_n_s_per_m: f64,
    pub loss_factor: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub buckling_load_n: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub modal_summary: Option<ModalProvenance>,
}

#[derive(Debug, Clone, Serialize)]
pub struct GravityReport {
    pub gravity_m_per_s2: [f64; 3],
    pub ground_leg_tensions_n: [f64; 6],
    pub ground_frequencies_hz: Vec<f64>,
    /// The springback to the relaxed 0 g pose: translation (m) of the reference point.
    pub flight_springback_translation_m: [f64; 3],
    /// ... and rotation vector (rad).
    pub flight_springback_rotation_rad: [f64; 3],
    /// At the relaxed 0 g pose.
    pub flight_frequencies_hz: Vec<f64>,
    pub flight_minus_ground_hz: Vec<f64>,
    /// Had the platform stayed at the 1 g pose.
    pub flight_at_ground_pose_frequencies_hz: Vec<f64>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Units {
    pub length: &'static str,
    pub angle: &'static str,
    pub dof_order: [&'static str; 6],
    pub stiffness: &'static str,
    pub mass_matrix: &'static str,
    pub impulse: &'static str,
    pub mode_shapes: &'static str,
    pub damping_matrix: &'static str,
    pub decay_rate: &'static str,
    pub tension: &'static str,
}

pub const UNITS: Units = Units {
    length: "m",
    angle: "rad",
    dof_order: DOF_NAMES,
    stiffness: "N/m (translation block), N/rad and N m/m (coupling), N m/rad (rotation block)",
    mass_matrix: "kg, kg m, kg m^2 by block",
    impulse: "N s for forces, N m s for torques",
    mode_shapes: "mass-normalised (Phi^T M Phi = I), one vector per mode in DOF order",
    damping_matrix: "N s/m (translation block), N s/rad and N m s/m (coupling), N m s/rad (rotation block)",
    decay_rate: "1/s: terms are exp(-decay_rate t) (amplitude sin(2 pi f t) + cos_amplitude cos(2 pi f t))",
    tension: "N, tension positive",
};

#[derive(Debug, Clone, Serialize)]
pub struct GeometryReport {
    pub kind: &'static str,
    /// The 6-3 quantities of Eqs. 1-5, for a six-three geometry.
    pub derived: Option<Derived>,
    pub base_points: [[f64; 3]; 6],
    pub platform_points: [[f64; 3]; 6],
    pub leg_lengths_m: [f64; 6],
    pub leg_directions: [[f64; 3]; 6],
}

#[derive(Debug, Clone, Serialize)]
pub struct Derived {
    pub platform_radius_m: f64,
    pub base_radius_m: f64,
    pub base_angle_deg: f64,
    pub leg_length_m: f64,
    pub bipod_base_length_m: f64,
    pub bipod_angle_deg: f64,
    pub offset_m: f64,
    pub height_m: f64,
    pub leg_angle_deg: f64,
}

#[derive(Debug, Clone, Serialize)]
pub struct ImpulseReport {
    pub input: &'static str,
    pub impulse: f64,
    pub outputs: Vec<OutputReport>,
}

#[derive(Debug, Clone, Serialize)]
pub struct OutputReport {
    pub dof: &'static str,
    pub terms: Vec<TermReport>,
}

/// One term as JSON: with damping, every term carries its `decay_rate` (1/s).
#[derive(Debug, Clone, Serialize)]
pub struct TermReport {
    pub frequency_hz: f64,
    pub amplitude: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub decay_rate: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cos_amplitude: Option<f64>,
}

impl TermReport {
    pub fn new(t: &Term, damped: bool) -> Self {
        Self {
            frequency_hz: t.frequency_hz,
            amplitude: t.amplitude,
            decay_rate: damped.then_some(t.decay_rate_per_s),
            cos_amplitude: (t.cos_amplitude != 0.0).then_some(t.cos_amplitude),
        }
    }
}

/// A joint in words.
fn describe_joint(j: &Joint) -> String {
    let r = |x: &Rotational| match x {
        Rotational::Rigid => "rigid".to_string(),
        Rotational::Spring { n_m_per_rad } if *n_m_per_rad == 0.0 => "free".to_string(),
        Rotational::Spring { n_m_per_rad } => format!("{n_m_per_rad:.3e}"),
    };
    if *j == Joint::RIGID {
        "clamped".into()
    } else if *j == Joint::SPHERICAL {
        "spherical".into()
    } else {
        format!(
            "flexure {} / {} N m/rad (bending / torsion)",
            r(&j.bending),
            r(&j.torsion)
        )
    }
}

/// A leg's model in words.
fn describe_leg(p: &LegProperties) -> String {
    match &p.elastic {
        LegElastic::AxialOnly => "axial strut, spherical joints".into(),
        LegElastic::Chain(c) => {
            let strut = match c.strut() {
                Strut::Rigid => "rigid strut".to_string(),
                Strut::Beam(b) => match b.theory() {
                    BeamTheory::EulerBernoulli => "Euler-Bernoulli beam".to_string(),
                    BeamTheory::Timoshenko { shear_coefficient } => {
                        format!("Timoshenko beam (kappa {shear_coefficient:.4})")
                    }
                },
            };
            format!(
                "{strut}; base {}; platform {}",
                describe_joint(c.base()),
                describe_joint(c.platform())
            )
        }
        LegElastic::Matrix {
            matrix,
            modal: None,
        } => {
            let h = matrix.point_m();
            format!("6x6 leg matrix given at [{}, {}, {}] m", h.x, h.y, h.z)
        }
        LegElastic::Matrix { modal: Some(m), .. } => format!(
            "modal summary: axial mode {} at {:.2} Hz retains {:.1}% of the axial mass",
            m.mode,
            m.frequency_hz,
            100.0 * m.retained_fraction
        ),
    }
}

fn rows(m: &Mat6) -> [[f64; 6]; 6] {
    std::array::from_fn(|i| std::array::from_fn(|j| m[(i, j)]))
}

impl Report {
    pub fn try_new(loaded: &Loaded, a: &Analysis, impulse: f64) -> Result<Self, SummaryError> {
        let model: &Model = &loaded.model;
        let g = &model.geometry;
        let derived = g.six_three().map(|(p, d)| Derived {
            platform_radius_m: p.platform_radius_m,
            base_radius_m: p.base_radius_m,
            base_angle_deg: p.base_angle_rad.to_degrees(),
            leg_length_m: p.leg_length_m,
            bipod_base_length_m: d.bipod_base_length_m,
            bipod_angle_deg: d.bipod_angle_rad.to_degrees(),
            offset_m: d.offset_m,
            height_m: d.height_m,
            leg_angle_deg: d.leg_angle_rad.to_degrees(),
        });
        let legs = g.legs();
        let damped = a.damped_modes.is_some();
        let tensions = model.leg_tensions_n();
        let leg_physics = (0..6)
            .map(|i| {
                let p = &model.legs[i];
                LegReport {
                    model: describe_leg(p),
                    axial_stiffness_n_per_m: p.axial.stiffness_n_per_m(legs[i].length_m),
                    tension_n: tensions[i],
                    damping_n_s_per_m: p.damping_n_s_per_m,
                    loss_factor: p.loss_factor,
                    buckling_load_n: buckling_load_n(model, i).map(|(p, _)| p),
                    modal_summary: match &p.elastic {
                        LegElastic::Matrix { modal, .. } => *modal,
                        _ => None,
                    },
                }
            })
            .collect();
        let frequency_contributions = frequency_contributions(model)
            .map_err(|e| SummaryError::context("frequency contributions", &e))?;
        let gravity = gravity_effect(model)
            .map_err(|e| SummaryError::context("ground test and flight", &e))?
            .map(|e| GravityReport {
                gravity_m_per_s2: e.gravity_m_per_s2.into(),
                ground_leg_tensions_n: e.ground_tensions_n,
                ground_frequencies_hz: e.ground_hz.iter().copied().collect(),
                flight_springback_translation_m: [
                    e.springback[0],
                    e.springback[1],
                    e.springback[2],
                ],
                flight_springback_rotation_rad: [e.springback[3], e.springback[4], e.springback[5]],
                flight_frequencies_hz: e.flight_hz.iter().copied().collect(),
                flight_minus_ground_hz: e.difference_hz().iter().copied().collect(),
                flight_at_ground_pose_frequencies_hz: e
                    .flight_at_ground_pose_hz
                    .iter()
                    .copied()
                    .collect(),
            });
        let massless_leg_frequencies_hz = if model.has_strut_mass() {
            let m = model.with_massless_legs();
            let a = m.assembled();
            let modes = crate::modes::Modes::try_new(
                &crate::math::to_dynamic(&a.stiffness),
                &crate::math::to_dynamic(&a.mass),
            )
            .map_err(|e| SummaryError::context("massless-leg modes", &e))?;
            Some(modes.frequencies_hz().iter().copied().collect())
        } else {
            None
        };
        let hexapod_hz: Vec<f64> = a.modes.frequencies_hz().iter().copied().collect();
        let hexapod_shapes = a.modes.shape_vectors();
        let (frequencies_hz, dofs, mode_shapes, rigid_body_modes, held_base) =
            if matches!(model.base, crate::model::Base::Free(_)) {
                let system = crate::system::LinearSystem::of_model(model);
                let whole = system
                    .modes()
                    .map_err(|e| SummaryError::context("the whole model's modes", &e))?;
                let flexible = whole.flexible();
                (
                    flexible.frequencies_hz().iter().copied().collect(),
                    system.dofs().to_vec(),
                    flexible.shape_vectors(),
                    Some(whole.len() - flexible.len()),
                    Some(HeldBaseReport {
                        frequencies_hz: hexapod_hz,
                        mode_shapes: hexapod_shapes,
                    }),
                )
            } else {
                (
                    hexapod_hz,
                    DOF_NAMES.iter().map(|d| d.to_string()).collect(),
                    hexapod_shapes,
                    None,
                    None,
                )
            };
        Ok(Self {
            name: model.name.clone(),
            source: loaded.origin(),
            physics: super::physics_names(model),
            massless_leg_frequencies_hz,
            units: UNITS,
            reference_point: model.reference_m.into(),
            geometry: GeometryReport {
                kind: if derived.is_some() {
                    "six-three"
                } else {
                    "points"
                },
                derived,
                base_points: legs.map(|l| l.base_point_m.into()),
                platform_points: legs.map(|l| l.platform_point_m.into()),
                leg_lengths_m: legs.map(|l| l.length_m),
                leg_directions: legs.map(|l| l.unit.into()),
            },
            leg_stiffness_n_per_m: model.axial_stiffnesses_n_per_m(),
            stiffness: rows(&a.stiffness.matrix),
            mass_matrix: rows(&a.mass_matrix),
            frequencies_hz,
            dofs,
            mode_shapes,
            rigid_body_modes,
            held_base,
            impulse_responses: a
                .table_a2
                .iter()
                .enumerate()
                .map(|(k, r)| ImpulseReport {
                    input: LOAD_NAMES[k],
                    impulse,
                    outputs: (0..6)
                        .map(|d| OutputReport {
                            dof: DOF_NAMES[d],
                            terms: r
                                .terms(d)
                                .iter()
                                .map(|t| TermReport::new(t, damped))
                                .collect(),
                        })
                        .collect(),
                })
                .collect(),
            leg_physics,
            frequency_contributions,
            gravity,
            damping_matrix: damped.then(|| rows(&a.damping_matrix)),
            damped_modes: a.damped_modes.clone(),
        })
    }
}
