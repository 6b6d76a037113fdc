//! Validation of what a leg holds beyond its axial stiffness (beam section, end conditions,
//! flexure joints, a direct matrix, a modal summary), of the loads (preloads, gravity, Euler
//! buckling, stability) and of the damping (loss factors, modal ratios). Keys are named as
//! written: `legs.joints.base_bending_stiffness`, `legs.per_leg[2].matrix`, ...

use std::collections::HashMap;

use super::file::{
    BeamTheoryName, DampingTable, EndConditionsName, EnvironmentTable, JointsTable, LegKind,
    LegTable, ModelFile, SectionName,
};
use super::modal_summary::{AxialReduction, ModalSummary};
use super::validate::{absent, positive};
use super::{ModelError, Problem, Resolver, Warning};
use crate::geometry::{Geometry, LEG_COUNT};
use crate::leg::beam::{
    BeamSection, BeamTheory, check_poissons_ratio, cowper_solid_circle, poisson_from_shear_modulus,
    shear_modulus_from_poisson,
};
use crate::leg::joint::{EndCondition, Joint, Rotational};
use crate::leg::{AxialStiffness, LegChain, LegElastic, LegMatrix, Strut};
use crate::math::{Mat6, Vec3, Vec6};
use crate::model::{Base, Model};
use crate::preload::buckling_load_n;
use crate::stiffness::SINGULAR_TOLERANCE;

/// A modal summary's leg length may differ from the mounted leg's by this much (relative)
/// before a warning.
const LENGTH_TOLERANCE: f64 = 1e-6;

/// What leg validation needs beyond the tables: the legs' lengths, the file reader, a cache of
/// modal summaries (one reduction per path), and the warnings so far.
pub(super) struct LegContext<'a> {
    lengths_m: [f64; LEG_COUNT],
    resolve: &'a Resolver<'a>,
    summaries: HashMap<String, AxialReduction>,
    pub(super) warnings: Vec<Warning>,
}

impl<'a> LegContext<'a> {
    pub(super) fn new(geometry: &Geometry, resolve: &'a Resolver<'a>) -> Self {
        Self {
            lengths_m: geometry.legs().map(|l| l.length_m),
            resolve,
            summaries: HashMap::new(),
            warnings: Vec::new(),
        }
    }
}

/// The kind a leg table implies by its own keys beyond `stiffness`, `youngs_modulus` and
/// `cross_section`: `matrix` or `modal_summary`.
pub(super) fn own_kind(entry: &LegTable) -> Option<LegKind> {
    match (entry.matrix.is_some(), entry.modal_summary.is_some()) {
        (true, false) => Some(LegKind::Matrix),
        (false, true) => Some(LegKind::ModalSummary),
        (true, true) => Some(LegKind::Matrix),
        (false, false) => None,
    }
}

/// A value from the leg's own table, else from `[legs]`, with the key it came from.
fn pick<T>(key: &str, name: &str, own: Option<T>, common: Option<T>) -> (String, Option<T>) {
    match (own, common) {
        (Some(v), _) => (format!("{key}.{name}"), Some(v)),
        (None, v) => (format!("legs.{name}"), v),
    }
}

/// A non-negative number (or absent).
fn non_negative(key: &str, value: Option<f64>) -> Result<Option<f64>, ModelError> {
    match value {
        Some(v) if v < 0.0 => Err(ModelError::new(key, Problem::Negative(v))),
        v => Ok(v),
    }
}

/// The leg's axial model and what it holds beyond it, for a leg of the given kind.
pub(super) fn elastic(
    key: &str,
    entry: &LegTable,
    shared: &LegTable,
    kind: LegKind,
    axial: AxialStiffness,
    leg: Option<usize>,
    context: &mut LegContext<'_>,
) -> Result<(AxialStiffness, LegElastic), ModelError> {
    let section_keys: [(&str, bool); 8] = [
        ("shear_modulus", entry.shear_modulus.is_some()),
        ("poissons_ratio", entry.poissons_ratio.is_some()),
        ("second_moment_x", entry.second_moment_x.is_some()),
        ("second_moment_y", entry.second_moment_y.is_some()),
        ("torsion_constant", entry.torsion_constant.is_some()),
        ("section", entry.section.is_some()),
        ("beam_theory", entry.beam_theory.is_some()),
        ("shear_coefficient", entry.shear_coefficient.is_some()),
    ];
    let refuse = |names: &[(&str, bool)], why: &str| -> Result<(), ModelError> {
        match names.iter().find(|(_, given)| *given) {
            Some((name, _)) => Err(ModelError::new(
                format!("{key}.{name}"),
                Problem::NotAllowed(why.to_string()),
            )),
            None => Ok(()),
        }
    };
    match kind {
        LegKind::Axial | LegKind::Beam => {
            let not = "only with kind = \"matrix\" or \"modal-summary\"";
            refuse(
                &[
                    ("matrix", entry.matrix.is_some()),
                    ("matrix_point", entry.matrix_point.is_some()),
                    ("modal_summary", entry.modal_summary.is_some()),
                ],
                not,
            )?;
            if kind == LegKind::Axial {
                refuse(&section_keys, "only with kind = \"beam\"")?;
            }
            let strut = match (kind, axial) {
                (
                    LegKind::Beam,
                    AxialStiffness::Beam {
                        youngs_modulus_pa,
                        cross_section_m2,
                    },
                ) => beam_section(key, entry, shared, youngs_modulus_pa, cross_section_m2)?
                    .map_or(Strut::Rigid, Strut::Beam),
                _ => Strut::Rigid,
            };
            let (ke, ends) = pick(
                key,
                "end_conditions",
                entry.end_conditions,
                shared.end_conditions,
            );
            let default_ends = match strut {
                Strut::Beam(_) => EndConditionsName::Clamped,
                Strut::Rigid => EndConditionsName::Pinned,
            };
            let (base_end, platform_end) = match ends.unwrap_or(default_ends) {
                EndConditionsName::Pinned => (EndCondition::Pinned, EndCondition::Pinned),
                EndConditionsName::Clamped => (EndCondition::Clamped, EndCondition::Clamped),
                EndConditionsName::ClampedPinned => (EndCondition::Clamped, EndCondition::Pinned),
                EndConditionsName::PinnedClamped => (EndCondition::Pinned, EndCondition::Clamped),
            };
            let own = entry.joints.clone().unwrap_or_default();
            let common = shared.joints.clone().unwrap_or_default();
            let joint = |end: EndCondition,
                         bending: fn(&JointsTable) -> Option<f64>,
                         torsion: fn(&JointsTable) -> Option<f64>,
                         names: [&str; 2]|
             -> Result<Joint, ModelError> {
                let default = Joint::of(end);
                let value = |f: fn(&JointsTable) -> Option<f64>, name: &str| {
                    let (k, v) = pick(key, &format!("joints.{name}"), f(&own), f(&common));
                    non_negative(&k, v)
                };
                let spring = |v: Option<f64>, d: Rotational| {
                    v.map_or(d, |n_m_per_rad| Rotational::Spring { n_m_per_rad })
                };
                Ok(Joint {
                    bending: spring(value(bending, names[0])?, default.bending),
                    torsion: spring(value(torsion, names[1])?, default.torsion),
                })
            };
            let base = joint(
                base_end,
                |j| j.base_bending_stiffness,
                |j| j.base_torsion_stiffness,
                ["base_bending_stiffness", "base_torsion_stiffness"],
            )?;
            let platform = joint(
                platform_end,
                |j| j.platform_bending_stiffness,
                |j| j.platform_torsion_stiffness,
                ["platform_bending_stiffness", "platform_torsion_stiffness"],
            )?;
            if strut == Strut::Rigid && base == Joint::SPHERICAL && platform == Joint::SPHERICAL {
                // The paper's leg: the core model's path.
                return Ok((axial, LegElastic::AxialOnly));
            }
            let chain = LegChain::try_new(strut, base, platform)
                .map_err(|e| ModelError::new(ke.clone(), e))?;
            Ok((axial, LegElastic::Chain(chain)))
        }
        LegKind::Matrix => {
            let not = "not with kind = \"matrix\"";
            refuse(&section_keys, not)?;
            refuse(
                &[
                    ("end_conditions", entry.end_conditions.is_some()),
                    ("joints", entry.joints.is_some()),
                    ("modal_summary", entry.modal_summary.is_some()),
                ],
                "not with kind = \"matrix\": the matrix is the whole leg, its joints included",
            )?;
            let (km, m) = pick(key, "matrix", entry.matrix, shared.matrix);
            let m = m.ok_or_else(|| {
                ModelError::new(
                    &km,
                    Problem::Missing("required with kind = \"matrix\" (6x6, SI units)".into()),
                )
            })?;
            let (_, point) = pick(key, "matrix_point", entry.matrix_point, shared.matrix_point);
            let k = Mat6::from_fn(|i, j| m[i][j]);
            let matrix = LegMatrix::try_new(&k, Vec3::from(point.unwrap_or_default()))
                .map_err(|e| ModelError::new(&km, e))?;
            Ok((
                AxialStiffness::Direct {
                    stiffness_n_per_m: matrix.axial_stiffness_n_per_m(),
                },
                LegElastic::Matrix {
                    matrix,
                    modal: None,
                },
            ))
        }
        LegKind::ModalSummary => {
            refuse(&section_keys, "not with kind = \"modal-summary\"")?;
            refuse(
                &[
                    ("end_conditions", entry.end_conditions.is_some()),
                    ("joints", entry.joints.is_some()),
                    ("matrix", entry.matrix.is_some()),
                    ("matrix_point", entry.matrix_point.is_some()),
                ],
                "not with kind = \"modal-summary\": the modal summary is the whole leg",
            )?;
            let (kp, path) = pick(
                key,
                "modal_summary",
                entry.modal_summary.clone(),
                shared.modal_summary.clone(),
            );
            let path = path.ok_or_else(|| {
                ModelError::new(
                    &kp,
                    Problem::Missing(
                        "required with kind = \"modal-summary\" (a path to the leg's modal summary)"
                            .into(),
                    ),
                )
            })?;
            let reduction = modal_reduction(&kp, &path, leg, context)?;
            Ok((
                AxialStiffness::Direct {
                    stiffness_n_per_m: reduction.axial_stiffness_n_per_m(),
                },
                LegElastic::Matrix {
                    matrix: reduction.matrix,
                    modal: Some(reduction.provenance()),
                },
            ))
        }
    }
}

/// Reads, validates and reduces a modal summary (once per path), with its warnings.
fn modal_reduction(
    key: &str,
    path: &str,
    leg: Option<usize>,
    context: &mut LegContext<'_>,
) -> Result<AxialReduction, ModelError> {
    let file_error = |error: ModelError| {
        ModelError::new(
            key,
            Problem::File {
                file: path.to_string(),
                error: Box::new(error),
            },
        )
    };
    if let Some(r) = context.summaries.get(path) {
        return Ok(*r);
    }
    let text = (context.resolve)(path).map_err(|e| ModelError::new(key, Problem::Invalid(e)))?;
    let summary = ModalSummary::from_toml_str(&text).map_err(file_error)?;
    let (reduction, warnings) = summary.axial_reduction().map_err(file_error)?;
    for w in warnings {
        context.warnings.push(Warning {
            key: key.to_string(),
            message: format!("{path}: {w}"),
        });
    }
    if let Some(l) = summary.length_m() {
        let legs: Vec<usize> = leg.map_or((0..LEG_COUNT).collect(), |i| vec![i]);
        if let Some(&i) = legs
            .iter()
            .find(|&&i| (context.lengths_m[i] / l - 1.0).abs() > LENGTH_TOLERANCE)
        {
            context.warnings.push(Warning {
                key: key.to_string(),
                message: format!(
                    "{path}: the modal summary is for a leg of length {l} m, leg {} is {:.6} m long; its stiffness is used as given",
                    i + 1,
                    context.lengths_m[i]
                ),
            });
        }
    }
    context.summaries.insert(path.to_string(), reduction);
    Ok(reduction)
}

/// A beam's bending section, when one is given (`None`: an axial-only strut).
fn beam_section(
    key: &str,
    entry: &LegTable,
    shared: &LegTable,
    youngs_modulus_pa: f64,
    area_m2: f64,
) -> Result<Option<BeamSection>, ModelError> {
    let (kg, g) = pick(
        key,
        "shear_modulus",
        entry.shear_modulus,
        shared.shear_modulus,
    );
    let (kn, nu) = pick(
        key,
        "poissons_ratio",
        entry.poissons_ratio,
        shared.poissons_ratio,
    );
    let (kix, ix) = pick(
        key,
        "second_moment_x",
        entry.second_moment_x,
        shared.second_moment_x,
    );
    let (kiy, iy) = pick(
        key,
        "second_moment_y",
        entry.second_moment_y,
        shared.second_moment_y,
    );
    let (kj, j) = pick(
        key,
        "torsion_constant",
        entry.torsion_constant,
        shared.torsion_constant,
    );
    let (ks, section) = pick(key, "section", entry.section, shared.section);
    let (kt, theory) = pick(key, "beam_theory", entry.beam_theory, shared.beam_theory);
    let (kk, kappa) = pick(
        key,
        "shear_coefficient",
        entry.shear_coefficient,
        shared.shear_coefficient,
    );
    let has_section = section.is_some() || ix.is_some() || iy.is_some() || j.is_some();
    if !has_section {
        let why = "only with a bending section (`section`, or `second_moment_x`, `second_moment_y` and `torsion_constant`)";
        for (k, given) in [
            (&kg, g.is_some()),
            (&kn, nu.is_some()),
            (&kt, theory.is_some()),
            (&kk, kappa.is_some()),
        ] {
            if given {
                return Err(ModelError::new(k, Problem::NotAllowed(why.into())));
            }
        }
        return Ok(None);
    }
    let (shear_modulus_pa, poissons_ratio) = match (g, nu) {
        (Some(_), Some(_)) => {
            return Err(ModelError::new(
                &kn,
                Problem::NotAllowed("give `shear_modulus` or `poissons_ratio`, not both".into()),
            ));
        }
        (Some(g), None) => {
            let g = positive(&kg, Some(g), "")?;
            (g, poisson_from_shear_modulus(youngs_modulus_pa, g))
        }
        (None, Some(nu)) => {
            let nu = check_poissons_ratio(nu).map_err(|e| ModelError::new(&kn, e))?;
            (shear_modulus_from_poisson(youngs_modulus_pa, nu), nu)
        }
        (None, None) => {
            return Err(ModelError::new(
                &kg,
                Problem::Missing(
                    "`shear_modulus` (Pa) or `poissons_ratio` is required with a bending section"
                        .into(),
                ),
            ));
        }
    };
    let theory = match theory.unwrap_or(BeamTheoryName::EulerBernoulli) {
        BeamTheoryName::EulerBernoulli => {
            absent(&kk, &kappa, "only with beam_theory = \"timoshenko\"")?;
            BeamTheory::EulerBernoulli
        }
        BeamTheoryName::Timoshenko => {
            let shear_coefficient = match (kappa, section) {
                (Some(k), _) => k,
                (None, Some(SectionName::SolidCircle)) => cowper_solid_circle(poissons_ratio),
                (None, None) => {
                    return Err(ModelError::new(
                        &kk,
                        Problem::Missing(
                            "required with beam_theory = \"timoshenko\" unless section = \"solid-circle\""
                                .into(),
                        ),
                    ));
                }
            };
            if !(shear_coefficient > 0.0 && shear_coefficient <= 1.0) {
                return Err(ModelError::new(
                    &kk,
                    Problem::Invalid(format!(
                        "shear coefficient must lie in (0, 1] (got {shear_coefficient})"
                    )),
                ));
            }
            BeamTheory::Timoshenko { shear_coefficient }
        }
    };
    let result = match section {
        Some(SectionName::SolidCircle) => {
            let why = "derived from section = \"solid-circle\"";
            absent(&kix, &ix, why)?;
            absent(&kiy, &iy, why)?;
            absent(&kj, &j, why)?;
            BeamSection::try_solid_circle(youngs_modulus_pa, shear_modulus_pa, area_m2, theory)
                .map_err(|e| ModelError::new(&ks, e))?
        }
        None => {
            let why = "required with a bending section (m^4)";
            let ix = positive(&kix, ix, why)?;
            let iy = positive(&kiy, iy, why)?;
            let j = positive(&kj, j, why)?;
            BeamSection::try_new(
                youngs_modulus_pa,
                shear_modulus_pa,
                area_m2,
                [ix, iy],
                j,
                theory,
            )
            .map_err(|e| ModelError::new(key, e))?
        }
    };
    Ok(Some(result))
}

/// A leg's loss factor: in `[0, 2)`, since a loss factor `η` gives damping ratios up to
/// `η / 2` and a damping ratio must stay below 1.
pub(super) fn loss_factor(key: &str, value: Option<f64>) -> Result<f64, ModelError> {
    let eta = non_negative(key, value)?.unwrap_or(0.0);
    if eta >= 2.0 {
        return Err(ModelError::new(
            key,
            Problem::Invalid(format!(
                "a loss factor must lie in [0, 2), as it gives damping ratios up to half its value (got {eta})"
            )),
        ));
    }
    Ok(eta)
}

/// `[environment] gravity`: allowed only on a fixed base (a free-floating spacecraft is in
/// free fall and its hexapod carries no weight).
pub(super) fn gravity(environment: &EnvironmentTable, base: &Base) -> Result<Vec3, ModelError> {
    let g = Vec3::from(environment.gravity);
    if g != Vec3::zeros() && matches!(base, Base::Free(_)) {
        return Err(ModelError::new(
            "environment.gravity",
            Problem::NotAllowed(
                "only with base.kind = \"fixed\": a free-floating base is in free fall, its hexapod carries no weight"
                    .into(),
            ),
        ));
    }
    Ok(g)
}

/// `[damping] modal_ratios`: six ratios, each in `[0, 1)`.
pub(super) fn modal_ratios(damping: &DampingTable) -> Result<Option<[f64; LEG_COUNT]>, ModelError> {
    let Some(ratios) = &damping.modal_ratios else {
        return Ok(None);
    };
    if ratios.len() != LEG_COUNT {
        return Err(ModelError::new(
            "damping.modal_ratios",
            Problem::Count {
                expected: LEG_COUNT,
                got: ratios.len(),
            },
        ));
    }
    for (j, &z) in ratios.iter().enumerate() {
        if !(0.0..1.0).contains(&z) {
            return Err(ModelError::new(
                format!("damping.modal_ratios[{j}]"),
                Problem::Invalid(format!("a damping ratio must lie in [0, 1) (got {z})")),
            ));
        }
    }
    Ok(Some(std::array::from_fn(|j| ratios[j])))
}

/// The key a leg's preload comes from.
fn preload_key(legs: &LegTable, leg: usize) -> String {
    match legs.per_leg.as_ref().and_then(|p| p.get(leg)) {
        Some(entry) if entry.preload.is_some() => format!("legs.per_leg[{leg}].preload"),
        _ => "legs.preload".to_string(),
    }
}

/// The loads: the weight must be carried, compressed beam legs must not buckle, the loaded
/// platform must stay stable; preloads out of equilibrium get a warning.
pub(super) fn check_loads(
    model: &Model,
    legs: &LegTable,
    warnings: &mut Vec<Warning>,
) -> Result<(), ModelError> {
    if !model.is_loaded() {
        return Ok(());
    }
    model
        .try_weight_tensions_n()
        .map_err(|e| ModelError::new("environment.gravity", Problem::Invalid(e.to_string())))?;
    let tensions = model.leg_tensions_n();
    for (i, &t) in tensions.iter().enumerate() {
        let Some((p_cr, ends)) = buckling_load_n(model, i) else {
            continue;
        };
        if -t >= p_cr {
            let key = if model.legs[i].preload_n < 0.0 {
                preload_key(legs, i)
            } else {
                "environment.gravity".to_string()
            };
            return Err(ModelError::new(
                key,
                Problem::Invalid(format!(
                    "leg {}: compressive load {:.6e} N exceeds its Euler buckling load {:.6e} N ({}, pi^2 E I_min / (K l)^2 with K = {})",
                    i + 1,
                    -t,
                    p_cr,
                    ends.name(),
                    ends.length_factor()
                )),
            ));
        }
    }
    let preloaded = model.legs.iter().any(|l| l.preload_n != 0.0);
    if preloaded {
        let r = model.preload_residual_wrench();
        warnings.push(Warning {
            key: "legs.preload".into(),
            message: format!(
                "a hexapod is statically determinate: the preloads need the external wrench [{:.4e}, {:.4e}, {:.4e}] N, [{:.4e}, {:.4e}, {:.4e}] N m at the reference point, taken as a dead load with no stiffness of its own",
                r[0], r[1], r[2], r[3], r[4], r[5]
            ),
        });
    }
    // Stability: the loaded K (scaled like the rank check) must stay positive definite.
    let k = model.stiffness().matrix;
    let l = model
        .geometry
        .length_scale_m(&model.reference_m)
        .max(f64::MIN_POSITIVE);
    let s = Vec6::new(1.0, 1.0, 1.0, 1.0 / l, 1.0 / l, 1.0 / l);
    let scaled = Mat6::from_fn(|i, j| s[i] * k[(i, j)] * s[j]);
    let eigen = nalgebra::SymmetricEigen::new((scaled + scaled.transpose()) * 0.5);
    let max = eigen
        .eigenvalues
        .iter()
        .fold(0.0_f64, |a, v| a.max(v.abs()));
    let min = eigen.eigenvalues.min();
    if min <= SINGULAR_TOLERANCE * max {
        let key = if preloaded {
            "legs.preload"
        } else {
            "environment.gravity"
        };
        return Err(ModelError::new(
            key,
            Problem::Invalid(format!(
                "the leg forces make the platform's equilibrium unstable: the loaded stiffness has a non-positive eigenvalue ({:.3e} of the largest)",
                min / max
            )),
        ));
    }
    Ok(())
}

/// The total modal damping ratios (given plus loss factors) must stay below 1.
pub(super) fn check_damping(model: &Model, file: &ModelFile) -> Result<(), ModelError> {
    let Some(ratios) = model.modal_damping_ratios() else {
        return Ok(());
    };
    for (j, &z) in ratios.iter().enumerate() {
        if z >= 1.0 {
            let given = model.modal_damping.map_or(0.0, |r| r[j]);
            let key = if file.damping.modal_ratios.is_some() && given > 0.0 {
                format!("damping.modal_ratios[{j}]")
            } else {
                "legs.loss_factor".to_string()
            };
            return Err(ModelError::new(
                key,
                Problem::Invalid(format!(
                    "mode {} gets a damping ratio {z:.4} (given {given}, plus {:.4} from the legs' loss factors); it must stay below 1",
                    j + 1,
                    z - given
                )),
            ));
        }
    }
    Ok(())
}
